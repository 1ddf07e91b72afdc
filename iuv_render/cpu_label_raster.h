#pragma once

// A CPU rasteriser for label images of a pinhole camera: face id, exact
// barycentric weights and camera depth per pixel centre, as the OSMesa pass
// makes them, but without llvmpipe's per-triangle vertex and setup cost,
// which dominates for a dense body mesh at label resolutions.
//
// Coverage: pixel centres (d3p convention: integers) tested against edge
// functions in 24.8 fixed point with a tie rule that gives a pixel on an edge
// shared by two triangles to exactly one of them (watertight, no double
// hits). Visibility: a z-buffer of 1/z, which is affine in the image; the
// nearer face wins, the first drawn on exact ties. Weights and depth: each
// covered pixel's ray intersected with its face once, after rasterisation.
// Triangles reaching in front of the near plane are skipped (they would need
// clipping; a body seen from at least near_m away has none).

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"

namespace d3p {

struct CpuRasterStats {
  int front_faces = 0;   // faces left after back-face and frustum culling
  int near_skipped = 0;  // faces skipped for crossing the near plane
  int covered_pixels = 0;
};

class CpuLabelRaster {
 public:
  // Rasterises `triangles` over world `vertices` for the pinhole `camera`
  // (distortion ignored) into face (CV_32S, triangle + 1, 0 background),
  // depth (CV_32F camera z, 0 background) and weights (CV_32FC2, the first two
  // barycentric weights), top row first. Buffers are reused between calls.
  CpuRasterStats Rasterize(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<std::array<int, 3>>& triangles, double near_m,
                           double far_m, bool cull_back_faces, cv::Mat* face, cv::Mat* depth,
                           cv::Mat* weights);

 private:
  // For a face, with the pixel's ray d(x, y) = ((x − cx)/fx, (y − cy)/fy, 1):
  // det = d·(e2 × e1), u·det = d·(e2 × s), v·det = d·(s × e1), each affine in
  // (x, y), and depth = t_num / det (Möller–Trumbore with s = −p0).
  struct FacePlane {
    double det[3], u[3], v[3];
    double t_num;
  };
  std::vector<Eigen::Vector3d> camera_points_;
  std::vector<std::array<std::int64_t, 2>> fixed_;  // image position, 1/256 pixel
  std::vector<FacePlane> planes_;                   // by triangle
  cv::Mat inverse_depth_;                           // z-buffer of 1/z (0 = empty)
};

}  // namespace d3p
