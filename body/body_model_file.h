#pragma once

// The .d3pbody file: a body model in one binary file (docs/formats.md).

#include <filesystem>
#include <string>
#include <string_view>

#include "body/body_model.h"

namespace d3p {

// The file format (docs/formats.md). Writing is atomic; reading checks the
// magic, version, section table, checksum and then BodyModel::Check(), and
// throws d3p::Error naming the file and what is wrong.
void WriteBodyModel(const BodyModel& model, const std::filesystem::path& path);
std::string SerializeBodyModel(const BodyModel& model);
BodyModel ReadBodyModel(const std::filesystem::path& path);
BodyModel ParseBodyModel(std::string_view bytes, std::string_view source);

}  // namespace d3p
