#include "model_build/population_centre.h"

#include <string>
#include <vector>

#include "core/error.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/tape_sheet.h"

namespace d3p {
namespace {

// Directions the centre leaves at zero (the sex: the mean is the mix).
constexpr const char* kUncentredDirections[] = {"upper_back", "sex"};

// What the survey's instruments and posture read beyond the mesh's geometric
// measure (docs/measurements.md, "Readings beyond the mesh"): the beam caliper across the
// chest meets its sides with the arms hanging against them (the mesh's arms
// are lifted into the A-pose, and the back's muscles flare free below
// them), and across the deltoids, which bulge out with the arms hanging;
// the tapes through the crotch pass over the genitals and into the
// buttocks' cleft, neither of which MakeHuman's smooth crotch has; the tape
// down the back follows the survey's erect back, which MakeHuman's woman's
// rounder back between the cervicale and the waist does not.
constexpr const char* kReadingOffsetMeasurements[] = {
    "chestbreadth",          "bideltoidbreadth",
    "crotchlengthomphalion", "crotchlengthposterioromphalion",
    "waistbacklength",       "verticaltrunkcircumferenceusa"};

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

namespace {

// The means of `sheet` fitted in a box of ±bound σ with a standard normal
// prior, the uncentred directions held at zero (the sheet's sex, when it
// gives one, holds the sex direction at that sex's value instead).
ShapeFitSummary FitMeans(const BodyModel& model, const TapeSheet& sheet, double bound) {
  const BodyMeasurer measurer(model);
  ShapeFitOptions options = AnsurCentreFitOptions();
  options.bound = bound;
  for (const char* name : kUncentredDirections) {
    const int k = model.FindBeta(name);
    if (k >= 0) options.fixed[kNumBoneScales + k] = 0;
  }
  return FitShape(model, measurer, sheet,
                  ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets), options);
}

}  // namespace

BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir,
                              double bound, ShapeFitSummary* summary) {
  ShapeFitSummary fit = FitMeans(model, AnsurMeanSheet(ansur_dir), bound);
  BodyParameters centre;
  centre.alpha = fit.shape.alpha;
  centre.beta = fit.shape.beta;
  if (summary) *summary = std::move(fit);
  return centre;
}

std::map<Sex, std::map<std::string, double>> SetSexMeasurementOffsets(
    BodyModel* model, const std::filesystem::path& ansur_dir, double bound) {
  const int sex = model->SexDirection();
  D3P_CHECK(sex >= 0) << "model '" << model->name << "' has no sex direction";
  model->measurement_offset_slopes_mm.clear();
  const BodyMeasurer measurer(*model);
  BodyEvaluator evaluator(*model);
  std::map<Sex, std::map<std::string, double>> offsets;
  for (Sex s : {Sex::kFemale, Sex::kMale}) {
    TapeSheet sheet = AnsurMeanSheet(ansur_dir, s);
    const TapeSheet readings = sheet;
    for (const char* name : kReadingOffsetMeasurements) sheet.mm[FindMeasurement(name)].reset();
    const ShapeFitSummary fit = FitMeans(*model, sheet, bound);
    const MeasurementVector mm = MeasureShape(measurer, &evaluator, fit.shape);
    for (const char* name : kReadingOffsetMeasurements) {
      const int i = FindMeasurement(name);
      offsets[s][name] = model->measurement_offsets_mm[name] + *readings.mm[i] - mm[i];
    }
  }
  const ShapeParameter& p = model->beta[sex];
  for (const char* name : kReadingOffsetMeasurements) {
    const double female = offsets[Sex::kFemale][name], male = offsets[Sex::kMale][name];
    const double slope = (male - female) / (p.male - p.female);
    model->measurement_offset_slopes_mm[name][p.name] = slope;
    model->measurement_offsets_mm[name] = female - slope * p.female;
  }
  return offsets;
}

}  // namespace d3p
