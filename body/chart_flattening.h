#pragma once

// The UV parameterisation of a body mesh's DensePose charts, and its statistics.
//
// Each chart is flattened by Tutte's embedding with mean-value weights
// (Floater 2003), its boundary on an ellipse whose axes follow the chart's
// length and width, so the map is fold-free; the ellipse is stretched into
// [0.01, 0.99]². Right charts copy their left twin's UVs at mirrored points,
// which is what the DensePose flip map assumes.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "body/mesh_topology.h"

namespace d3p {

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

// Per-corner UVs in [0,1]² (one triple per triangle). `stats` (optional) gets one entry per
// chart 1..24.
std::vector<std::array<Eigen::Vector2f, 3>> ParameterizeCharts(
    const std::vector<Eigen::Vector3d>& vertices, const Triangles& triangles,
    const std::vector<std::uint8_t>& charts, const std::vector<int>& vertex_mirror,
    const std::vector<int>& triangle_mirror, std::vector<ChartUvStats>* stats = nullptr);

// The statistics of given charts and UVs (as ParameterizeCharts reports them).
std::vector<ChartUvStats> MeasureCharts(const std::vector<Eigen::Vector3d>& vertices,
                                        const Triangles& triangles,
                                        const std::vector<std::uint8_t>& charts,
                                        const std::vector<std::array<Eigen::Vector2f, 3>>& uvs);

}  // namespace d3p
