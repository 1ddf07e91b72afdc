#pragma once

// Where d3p finds the shared data and the default body model, and loading a
// model by path or by default. (The default model is built above body/, by
// model_build/default_model.h.)

#include <filesystem>
#include <string_view>

#include "body/body_model.h"

namespace d3p {

// The shared data folder: $D3P_DATA_DIR, else the one the build was configured
// with (CMake's D3P_DATA_DIR); may not exist.
std::filesystem::path ConfiguredDataDir();

// bin/../share/d3p/<file> beside the running binary (where the build puts
// the default model and the shape prior).
std::filesystem::path InstalledSharePath(std::string_view file);
// Where d3p looks for the default model when none is given: $D3P_BODY_MODEL,
// else share/d3p/default_body.d3pbody beside the running executable's bin/.
std::filesystem::path DefaultBodyModelPath();
// Reads the default model from DefaultBodyModelPath(); throws d3p::Error
// saying what to do where that file does not exist.
BodyModel LoadDefaultBodyModel();
// Reads `path`, or the default model when `path` is empty.
BodyModel LoadBodyModel(const std::filesystem::path& path);

}  // namespace d3p
