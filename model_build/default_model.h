#pragma once

// The built-in default body model, generated deterministically from the
// shared data (docs/body_model.md, "The default model"), in named steps:
//
//  1. the ANSUR II population's sex ratio and pooled means;
//  2. MakeHuman's CC0 base mesh mixed to that sex ratio, in d3p's measurement
//     A-pose, subdivided to 26,758 vertices, made symmetric, with DensePose
//     charts and landmarks (model_build/template_body.h, landmark_rules.h);
//  3. the amount of MakeHuman's weight targets that best meets the three
//     trunk girths;
//  4. α and β that meet the eight proportioning means (proportioning.h);
//  5. the 1σ sizes of α and β from the survey's spread;
//  6. the shape fit to the pooled means of all 44 tape measurements baked in
//     as the rest shape, in rounds (population_centre.h), so that α = β = 0
//     is the mean person in every measurement;
//  7. UVs flattened, keypoints defined.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "core/progress.h"
#include "shape_from_measurements/shape_fit.h"

namespace d3p {

struct DefaultModelOptions {
  std::filesystem::path data_dir;  // the shared data: makehuman/ and ansur2/
  ProgressCallback progress;       // optional
  // Rounds of fit-then-bake of step 6 (0: keep the eight-measurement
  // proportioning only). The measurements place some landmarks and levels by
  // rules on the rest body (docs/measurements.md), so they move with the
  // bake, and the next round fits them where they now are; and the bake's
  // smoothing of self-intersections takes back part of a chest pressed into
  // the arms (docs/body_model.md, step 8).
  int centre_rounds = 3;

  bool Check(std::string* why) const;
};

struct DefaultModelSummary {
  double male_share = 0;         // of the ANSUR II subjects
  double weight_target = 0;      // the fitted MakeHuman weight-target amount
  int ansur_subjects = 0;
  std::map<std::string, double> targets_mm;   // ANSUR II pooled means of the eight
  std::map<std::string, double> model_mm;     // the built model at α = β = 0
  BodyParameters centre;                      // the sum of the rounds' centres (zero without rounds)
  ShapeFitSummary last_centre_fit;            // the last round's fit (before its bake)
  std::vector<std::string> log;               // one line per step

  // The eight proportioning measurements, target against model, one per line.
  std::string BriefReport() const;
};

// Throws d3p::Error naming the missing file or the failed step.
BodyModel BuildDefaultBodyModel(const DefaultModelOptions& options, DefaultModelSummary* summary = nullptr);

}  // namespace d3p
