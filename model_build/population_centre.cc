#include "model_build/population_centre.h"

#include <string>
#include <vector>

#include "shape_from_measurements/measurements.h"

namespace d3p {

ShapeFitOptions AnsurCentreFitOptions() {
  ShapeFitOptions o;
  o.bound = 8.0;
  o.pso.swarm_size = 48;
  o.pso.max_iterations = 120;
  o.pso.stall_iterations = 20;
  o.levenberg_marquardt_iterations = 30;
  o.local_evaluations = 3000;
  o.seed = 1;
  return o;
}

BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir,
                              ShapeFitSummary* summary) {
  const TapeSheet sheet = AnsurMeanSheet(ansur_dir);
  const BodyMeasurer measurer(model);
  ShapeFitSummary fit = FitShape(model, measurer, sheet,
                                 ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets),
                                 AnsurCentreFitOptions());
  BodyParameters centre;
  centre.alpha = fit.shape.alpha;
  centre.beta = fit.shape.beta;
  if (summary) *summary = std::move(fit);
  return centre;
}

}  // namespace d3p
