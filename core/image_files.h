#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

#include "core/content_hash.h"

namespace d3p {

// Encodes `image` as PNG and writes it atomically; throws d3p::Error naming the path.
// Returns the size and digest written.
FileDigest WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace d3p
