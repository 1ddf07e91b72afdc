#pragma once

// NumPy .npy files (format version 1.0, little-endian, C order), for label
// arrays that Python reads with numpy.load. An OpenCV matrix of H × W with C
// channels becomes shape (H, W) or (H, W, C).

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "core/content_hash.h"

namespace d3p {

// Depths CV_8U, CV_32S, CV_16F, CV_32F, CV_64F; throws d3p::Error otherwise.
std::string NpyBytes(const cv::Mat& array);
// Writes atomically; returns the size and digest written.
FileDigest WriteNpy(const std::filesystem::path& path, const cv::Mat& array);
// Writes a rows × cols × channels array of `depth` atomically, one row at a
// time: fill_row(y, row) fills the row's cols·channels values (`row` is
// zeroed first). For big label arrays that are never held whole in memory.
FileDigest WriteNpyByRows(const std::filesystem::path& path, int depth, int rows, int cols,
                          int channels, const std::function<void(int y, void* row)>& fill_row);
// Reads what NpyBytes writes (the same dtypes, C order); for tests and tools.
cv::Mat ParseNpy(std::string_view bytes, std::string_view source);

}  // namespace d3p
