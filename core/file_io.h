#pragma once

// File helpers. Every result file is written atomically: the contents go to a
// temporary file beside the target, are flushed to disk, then renamed over
// the target, so a crash leaves either the old file or the new one.

#include <filesystem>
#include <string>
#include <string_view>

namespace d3p {

// Reads a whole file; throws d3p::Error naming the file when it cannot.
std::string ReadTextFile(const std::filesystem::path& path);

// Writes `contents` to `path` atomically, creating missing parent folders.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Line and column (1-based) of byte `offset` in `text`, as "line L, column C".
std::string DescribeTextPosition(std::string_view text, size_t offset);

}  // namespace d3p
