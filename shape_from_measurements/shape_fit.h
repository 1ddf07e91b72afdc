#pragma once

// Body shape (α, β) from tape measurements, as the paper does it: minimise
//   E(z) = w₁ Σᵢ |fᵢ(z) − Mᵢ| + w₂ E_prior(z)
// over the measurements Mᵢ given (mm), with fᵢ the model's measurement
// functions and z the standardised shape coordinates (α/σ_α, β/σ_β) in a box
// of ±bound. The paper's weights are the defaults: w₁ = 8.0 per millimetre of
// absolute residual, w₂ = 0.8 per unit of E_prior (−log density, see
// shape_prior.h), so one millimetre weighs as much as 10 units of prior energy,
// about a 4.5σ step from the mean in one direction.
// A global search (seeded PSO, or one of NLopt's global methods) is followed
// by a local refinement from its best point: Levenberg–Marquardt (Ceres) on
// the energy with each |r| smoothed below 1 mm, then NLopt's LN_BOBYQA on E.

#include <map>
#include <string>

#include "body/body_evaluator.h"
#include "core/termination.h"
#include "shape_from_measurements/pso.h"
#include "shape_from_measurements/shape_prior.h"
#include "shape_from_measurements/tape_sheet.h"

namespace d3p {

enum class ShapeFitMethod { kPso, kCrs2, kEsch, kIsres, kMlsl };
const char* ShapeFitMethodName(ShapeFitMethod method);        // "pso", "crs2", …
ShapeFitMethod ParseShapeFitMethod(const std::string& name);  // throws naming the valid ones

// The fit's swarm: 24 particles, 40 iterations (the local stages do the
// rest; more buys nothing on the ANSUR II subjects, docs/measurements.md),
// with no early stop inside them (stall_iterations = max_iterations): an
// early stop can leave an extreme shape drawn from the prior in the wrong
// basin, where the full 40 iterations and then 30 of LM reach its own
// (docs/measurements.md, "The fit" and the synthetic round trip).
inline PsoOptions DefaultShapePso() {
  PsoOptions o;
  o.swarm_size = 24;
  o.max_iterations = 40;
  o.stall_iterations = 40;
  return o;
}

struct ShapeFitOptions {
  ShapeFitMethod method = ShapeFitMethod::kPso;
  double measurement_weight = 8.0;          // w₁, per mm
  double prior_weight = 0.8;                // w₂
  double bound = 4.0;                       // |zᵢ| ≤ bound
  PsoOptions pso = DefaultShapePso();       // its seed is replaced by `seed`
  int global_evaluations = 4000;            // budget of the NLopt global methods
  bool refine = true;                       // LM, then LN_BOBYQA, from the global best
  int levenberg_marquardt_iterations = 30;  // 0: BOBYQA only
  int local_evaluations = 1000;
  double local_relative_tolerance = 1e-7;  // on E
  unsigned seed = 1;
  // Standardised coordinates held at a value (index into z: α then β): the
  // search moves the others only. The sheet's sex adds the model's sex
  // direction when use_sheet_sex is on.
  std::map<int, double> fixed;
  bool use_sheet_sex = true;
  bool Check(std::string* why) const;
};

struct ShapeFitSummary {
  BodyParameters shape;
  MeasurementVector fitted{};  // all 44 of the fitted shape
  TapeSheet targets;
  double energy = 0, prior_energy = 0;
  double mean_abs_residual_mm = 0, max_abs_residual_mm = 0;
  int global_evaluations = 0, local_evaluations = 0;
  double seconds = 0;
  std::string method;
  unsigned seed = 0;
  // How the last stage ended (the global search's when there is no
  // refinement), and each stage's end in words.
  Termination termination = Termination::kFailure;
  std::string message;

  bool IsSolutionUsable() const { return IsUsable(termination); }
  std::string BriefReport() const;  // one line: residuals, energy, evaluations, how it ended
};

// `model` and `measurer` as for ShapeMeasurementFunction; at least one
// measurement must be given.
ShapeFitSummary FitShape(const BodyModel& model, const BodyMeasurer& measurer,
                         const TapeSheet& targets, const ShapePrior& prior,
                         const ShapeFitOptions& options);

// The coordinates `options` and the sheet hold fixed for `model`: options.fixed,
// and with use_sheet_sex and a sheet that gives the sex, the model's sex
// direction (a β with female and male values) at that sex's value; a model
// without one (the default model today) fits the same with or without it.
std::map<int, double> FixedCoordinates(const BodyModel& model, const TapeSheet& sheet,
                                       const ShapeFitOptions& options);

// z ↔ (α, β) with the model's parameter sigmas.
BodyParameters ShapeFromStandardised(const BodyModel& model, const Eigen::VectorXd& z);
Eigen::VectorXd StandardisedFromShape(const BodyModel& model, const BodyParameters& shape);

}  // namespace d3p
