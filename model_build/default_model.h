#pragma once

// The built-in default body model, generated deterministically from the
// shared data (docs/body_model.md, "The default model"), in named steps:
//
//  1. the ANSUR II population's sex ratio and pooled means;
//  2. MakeHuman's CC0 base mesh mixed to that sex ratio, in d3p's measurement
//     A-pose, subdivided to 26,758 vertices, made symmetric, with DensePose
//     charts and landmarks (model_build/template_body.h,
//     body/chart_assignment.h, landmark_rules.h);
//  3. the amounts of MakeHuman's weight and muscle targets that best meet
//     the trunk's girths, breadths and depths (the chest breadth left out);
//     the sex field, the male targets' body less the female's at his
//     stature; the armpit's
//     skinning weights diffused (template_body.h);
//  4. α and β that meet the eight proportioning means (proportioning.h),
//     baked in with the template's β directions (shape_space.h);
//  5. the β basis on the proportioned body, the 1σ sizes of α and β from
//     the survey's spread (SetShapeSigmasFromAnsur, proportioning.h), the
//     sex's values and the pooled reading offsets (population_centre.h);
//  6. the shape fit to the pooled means of all 44 tape measurements baked in
//     as the rest shape, in rounds (population_centre.h), so that α = β = 0
//     is the mean person in every measurement; then the shape space's own
//     β directions with the sex, each sex's reading offsets, and two more
//     rounds of the centre in that space;
//  7. UVs flattened (body/chart_flattening.h), keypoints defined
//     (landmark_rules.h); the mean body and every direction checked.
// docs/body_model.md numbers the same work in eleven finer steps.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "body/surface_quality.h"
#include "core/progress.h"
#include "model_build/template_body.h"
#include "shape_from_measurements/shape_fit.h"

namespace d3p {

struct DefaultModelOptions {
  std::filesystem::path data_dir;  // the shared data: makehuman/ and ansur2/
  ProgressCallback progress;       // optional
  // Rounds of step 6's fit-then-bake; 0 keeps the eight-measurement
  // proportioning only (`d3p body build-default --uncentred`). One round
  // does not settle: the measurements place some landmarks and levels by
  // rules on the rest body (docs/measurements.md), so these move with each
  // bake and the next round fits them where they are; and the bake's
  // smoothing of self-intersections takes back part of a chest pressed into
  // the arms. Three rounds meet the 44 means closely (docs/body_model.md,
  // "The default model", the population centre).
  int centre_rounds = 3;

  bool Check(std::string* why) const;
};

struct DefaultModelSummary {
  double male_share = 0;                                 // of the ANSUR II subjects
  std::map<std::string, double> measurement_offsets_mm;  // set before the centring
  // Then by sex, once the shape space is whole (SetSexMeasurementOffsets).
  std::map<Sex, std::map<std::string, double>> sex_measurement_offsets_mm;
  MakeHumanAmounts makehuman;       // the fitted amounts of MakeHuman's weight and muscle targets
  double female_to_male_scale = 1;  // the sex field's woman scaled by this to the man's stature
  int ansur_subjects = 0;
  std::map<std::string, double> targets_mm;  // ANSUR II pooled means of the eight
  std::map<std::string, double> model_mm;    // the built model at α = β = 0
  BodyParameters centre;                     // the sum of the rounds' centres (zero without rounds)
  ShapeFitSummary last_centre_fit;           // the last round's fit (before its bake)
  std::vector<std::string> log;              // one line per step
  SurfaceQuality template_quality;           // MakeHuman mixed, A-pose (step 2)
  SurfaceQuality model_quality;              // the built model at rest
  std::vector<DirectionSurface> direction_quality;  // each direction at ±3σ

  // The eight proportioning measurements, target against model, one per line.
  std::string BriefReport() const;
};

// Throws d3p::Error naming the missing file or the failed step.
BodyModel BuildDefaultBodyModel(const DefaultModelOptions& options,
                                DefaultModelSummary* summary = nullptr);

}  // namespace d3p
