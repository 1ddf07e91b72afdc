#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

namespace d3p {

// Encodes `image` as PNG and writes it atomically; throws d3p::Error naming the path.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace d3p
