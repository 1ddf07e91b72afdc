#pragma once

// DensePose charts and their UV parameterisation for a skinned body mesh.
//
// Charts: each triangle gets the body part its skinning weights favour
// (torso, head, upper/lower arm, hand, upper/lower leg, foot), split into the
// 24 DensePose charts by side (the subject's left is +y) and by front/back:
// limbs by which side of their bone axis the triangle lies (x), the torso by
// which side of its cross-section's centre, the head into right/left halves.
// The left side is labelled and the right mirrors it, so the labelling is
// exactly symmetric on a symmetric mesh; islands are merged into neighbours so
// that every chart is one connected piece.
//
// UVs: each chart is flattened by Tutte's embedding with mean-value weights
// (Floater 2003), its boundary on an ellipse whose axes follow the chart's
// length and width, so the map is fold-free; the ellipse is stretched into
// [0.01, 0.99]². Right charts copy their left twin's UVs at mirrored points,
// which is what the DensePose flip map assumes.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "body/mesh_topology.h"
#include "body/skinning.h"

namespace d3p {

std::vector<std::uint8_t> AssignCharts(const Skeleton& skeleton, const SkeletonRest& rest, const SkinnedMesh& mesh,
                                       const Triangles& triangles, const std::vector<int>& triangle_mirror);

struct ChartUvStats {
  int chart = 0;
  int triangles = 0;
  int components = 0;
  int boundary_loops = 0;
  int flipped = 0;  // triangles whose UV orientation differs from the chart's or is degenerate
  // Area distortion: per triangle (UV area share) / (3D area share); the 1st
  // and 99th percentiles.
  double area_ratio_p01 = 0, area_ratio_p99 = 0;
  double within_factor_4 = 0;  // share of triangles with a ratio in [1/4, 4]
};

// Per-corner UVs in [0,1]² (one triple per triangle). `stats` (optional) gets one entry per chart 1..24.
std::vector<std::array<Eigen::Vector2f, 3>> ParameterizeCharts(const std::vector<Eigen::Vector3d>& vertices,
                                                               const Triangles& triangles,
                                                               const std::vector<std::uint8_t>& charts,
                                                               const std::vector<int>& vertex_mirror,
                                                               const std::vector<int>& triangle_mirror,
                                                               std::vector<ChartUvStats>* stats = nullptr);

// The statistics of given charts and UVs (as ParameterizeCharts reports them).
std::vector<ChartUvStats> MeasureCharts(const std::vector<Eigen::Vector3d>& vertices, const Triangles& triangles,
                                        const std::vector<std::uint8_t>& charts,
                                        const std::vector<std::array<Eigen::Vector2f, 3>>& uvs);

}  // namespace d3p
