#pragma once

// A straightforward CPU rasteriser with a z-buffer, independent of OpenGL:
// the truth for the label renderer's tests and its benchmark baseline. A pixel
// belongs to a triangle when its centre lies inside the triangle's projection
// (corners through the full camera model, edges straight in the image); the
// nearest triangle by interpolated camera depth wins.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"

namespace d3p::simulation {

struct CpuRaster {
  cv::Mat face;   // CV_32S, triangle + 1, 0 background
  cv::Mat depth;  // CV_32F, camera z, 0 background
};

CpuRaster RasterizeOnCpu(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                         const std::vector<std::array<int, 3>>& triangles);

}  // namespace d3p::simulation
