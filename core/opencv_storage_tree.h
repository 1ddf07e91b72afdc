#pragma once

// Reads OpenCV FileStorage text (YAML "%YAML:1.0" or XML "<opencv_storage>")
// into a JSON tree, so that OpenCV calibration files are read with the same
// checked field access as every other format. Parsing is done by yaml-cpp and
// tinyxml2 rather than cv::FileStorage, whose parser aborts the process on
// some malformed inputs (found by fuzzing OpenCV 4.6).
//
// Maps become objects, sequences arrays; an opencv-matrix becomes
// {"rows", "cols", "dt", "data": [...]}. Plain scalars that read as numbers
// become numbers (.nan/.inf included, for the caller to reject); others strings.

#include <nlohmann/json.hpp>
#include <string_view>

namespace d3p {

// Throws d3p::Error naming `source` and the line on syntax errors.
nlohmann::json ParseOpenCvStorageTree(std::string_view text, std::string_view source);

}  // namespace d3p
