#include "model_build/population_centre.h"

#include <string>
#include <vector>

#include "core/error.h"
#include "shape_from_measurements/measurements.h"

namespace d3p {
namespace {

// Directions the centre leaves at zero (the sex: the mean is the mix).
constexpr const char* kUncentredDirections[] = {"upper_back", "sex"};

// What the survey's instruments and posture read beyond the mesh's geometric
// measure (docs/measurements.md, "Readings"): the beam caliper across the
// chest meets its sides with the arms hanging against them (the mesh's arms
// are lifted into the A-pose, and the back's muscles flare free below
// them); the tapes through the crotch pass over the genitals and into the
// buttocks' cleft, neither of which MakeHuman's smooth crotch has.
constexpr const char* kReadingOffsetMeasurements[] = {
    "chestbreadth", "crotchlengthomphalion", "crotchlengthposterioromphalion",
    "verticaltrunkcircumferenceusa"};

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

std::map<std::string, double> SetMeasurementOffsets(BodyModel* model,
                                                   const std::filesystem::path& ansur_dir) {
  const TapeSheet sheet = AnsurMeanSheet(ansur_dir);
  model->measurement_offsets_mm.clear();
  const BodyMeasurer measurer(*model);
  BodyEvaluator evaluator(*model);
  const MeasurementVector mm = MeasureShape(measurer, &evaluator, BodyParameters());
  for (const char* name : kReadingOffsetMeasurements) {
    const int i = FindMeasurement(name);
    D3P_CHECK(i >= 0 && sheet.mm[i]) << name;
    model->measurement_offsets_mm[name] = *sheet.mm[i] - mm[i];
  }
  return model->measurement_offsets_mm;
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
