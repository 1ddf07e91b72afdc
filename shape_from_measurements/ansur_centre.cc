#include "shape_from_measurements/ansur_centre.h"

#include <string>
#include <vector>

#include "body/anthropometry.h"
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

TapeSheet AnsurMeanSheet(const std::filesystem::path& ansur_dir) {
  std::vector<std::string> columns;
  for (const auto& m : Measurements()) columns.emplace_back(m.name);
  const auto files = AnsurSharedFiles(ansur_dir);
  int subjects = 0;
  const auto means = AnsurPooledMeans({files[0], files[1]}, columns, &subjects);
  TapeSheet sheet;
  sheet.source = "ANSUR II pooled means of " + std::to_string(subjects) + " subjects (" + ansur_dir.string() + ")";
  for (int i = 0; i < kNumMeasurements; ++i) sheet.mm[i] = means.at(columns[i]);
  return sheet;
}

BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir, ShapeFitReport* report) {
  const TapeSheet sheet = AnsurMeanSheet(ansur_dir);
  const BodyMeasurer measurer(model);
  ShapeFitReport fit = FitShape(model, measurer, sheet, ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets), AnsurCentreFitOptions());
  BodyParameters centre;
  centre.alpha = fit.shape.alpha;
  centre.beta = fit.shape.beta;
  if (report) *report = std::move(fit);
  return centre;
}

}  // namespace d3p
