#pragma once

// The built-in default body model, generated deterministically from the
// shared data: MakeHuman's CC0 base mesh and skeleton weights, mixed with
// MakeHuman's macro targets to the ANSUR II population's sex ratio and
// weight, turned into d3p's measurement A-pose, subdivided to about 27,000
// vertices, proportioned with α/β to the ANSUR II pooled means, then given
// DensePose charts, UVs, the β directions, landmarks and keypoints
// (docs/body_model.md, "The default model").

#include <filesystem>
#include <map>
#include <string>

#include "body/body_model.h"
#include "core/progress.h"

namespace d3p {

struct DefaultModelOptions {
  std::filesystem::path data_dir;  // the shared data: makehuman/ and ansur2/
  ProgressCallback progress;       // optional
};

struct DefaultModelReport {
  double male_share = 0;         // of the ANSUR II subjects
  double weight_target = 0;      // the fitted MakeHuman weight-target amount
  int ansur_subjects = 0;
  std::map<std::string, double> targets_mm;   // ANSUR II pooled means
  std::map<std::string, double> model_mm;     // the built model at α = β = 0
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
// Reads the default model from DefaultBodyModelPath(); where that file does
// not exist, builds it from $D3P_DATA_DIR (or the configured data folder)
// and says so in the log. Throws d3p::Error with what to do otherwise.
BodyModel LoadDefaultBodyModel();
// Reads `path`, or the default model when `path` is empty.
BodyModel LoadBodyModel(const std::filesystem::path& path);

}  // namespace d3p
