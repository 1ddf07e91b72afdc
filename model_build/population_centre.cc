#include "model_build/population_centre.h"

#include <string>
#include <vector>

#include "shape_from_measurements/measurements.h"

namespace d3p {
namespace {

// Directions the centre leaves at zero (the sex: the mean is the mix).
constexpr const char* kUncentredDirections[] = {"upper_back", "sex"};

}  // namespace

ShapeFitOptions AnsurCentreFitOptions() {
  ShapeFitOptions o;
  o.bound = 3.0;
  o.pso.swarm_size = 48;
  o.pso.max_iterations = 120;
  o.pso.stall_iterations = 20;
  o.levenberg_marquardt_iterations = 30;
  o.local_evaluations = 3000;
  o.seed = 1;
  return o;
}

BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir,
                              double bound, ShapeFitSummary* summary) {
  const TapeSheet sheet = AnsurMeanSheet(ansur_dir);
  const BodyMeasurer measurer(model);
  ShapeFitOptions options = AnsurCentreFitOptions();
  options.bound = bound;
  for (const char* name : kUncentredDirections) {
    const int k = model.FindBeta(name);
    if (k >= 0) options.fixed[kNumBoneScales + k] = 0;
  }
  ShapeFitSummary fit = FitShape(model, measurer, sheet,
                                 ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets),
                                 options);
  BodyParameters centre;
  centre.alpha = fit.shape.alpha;
  centre.beta = fit.shape.beta;
  if (summary) *summary = std::move(fit);
  return centre;
}

}  // namespace d3p
