#pragma once

// The built-in default body model, generated deterministically from the
// shared data: MakeHuman's CC0 base mesh and skeleton weights, mixed with
// MakeHuman's macro targets to the ANSUR II population's sex ratio and
// weight, turned into d3p's measurement A-pose, subdivided to about 27,000
// vertices, proportioned with α/β to the ANSUR II pooled means, then given
// DensePose charts, UVs, the β directions, landmarks and keypoints
// (docs/body_model.md, "The default model").

#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "core/progress.h"

namespace d3p {

struct DefaultModelOptions {
  std::filesystem::path data_dir;  // the shared data: makehuman/ and ansur2/
  ProgressCallback progress;       // optional
  // Optional: the shape (α, β; the pose is ignored) of the population's
  // centre on the proportioned model, baked in as its rest shape so that
  // α = β = 0 is the mean person in every measurement, not only the eight
  // proportioning ones. The shape fit to the ANSUR II means of all 44 tape
  // measurements lives above body/ (shape_from_measurements/ansur_centre.h);
  // `d3p body build-default` passes it.
  std::function<BodyParameters(const BodyModel&)> centre;
  // Rounds of fit-then-bake: the measurements place some landmarks and
  // levels by rules on the rest body (docs/measurements.md), so they move
  // with the bake, and the next round fits them where they now are; and the
  // bake's smoothing of self-intersections takes back part of a chest
  // pressed into the arms (docs/body_model.md, step 8).
  int centre_rounds = 3;
};

struct DefaultModelReport {
  double male_share = 0;         // of the ANSUR II subjects
  double weight_target = 0;      // the fitted MakeHuman weight-target amount
  int ansur_subjects = 0;
  std::map<std::string, double> targets_mm;   // ANSUR II pooled means
  std::map<std::string, double> model_mm;     // the built model at α = β = 0
  BodyParameters centre;                      // the sum of the rounds' centres (zero without options.centre)
  std::vector<std::string> log;               // one line per step
};

// The shared data folder: $D3P_DATA_DIR, else the one the build was configured
// with (CMake's D3P_DATA_DIR); may not exist.
std::filesystem::path ConfiguredDataDir();

BodyModel BuildDefaultBodyModel(const DefaultModelOptions& options, DefaultModelReport* report = nullptr);

// Where d3p looks for the default model when none is given: $D3P_BODY_MODEL,
// else share/d3p/default_body.d3pbody beside the running executable's bin/.
// bin/../share/d3p/<file> beside the running binary (where the build puts
// the default model and the shape prior).
std::filesystem::path InstalledSharePath(std::string_view file);
std::filesystem::path DefaultBodyModelPath();
// Reads the default model from DefaultBodyModelPath(); throws d3p::Error
// saying what to do where that file does not exist. (It is not built here:
// the build bakes in a shape fit that lives above body/.)
BodyModel LoadDefaultBodyModel();
// Reads `path`, or the default model when `path` is empty.
BodyModel LoadBodyModel(const std::filesystem::path& path);

}  // namespace d3p
