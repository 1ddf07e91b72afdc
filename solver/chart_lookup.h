#pragma once

// The IUV round trip's inverse: the model's surface point with a given
// DensePose chart and (u, v), as a face and barycentric weights. Each chart's
// UV triangles are rasterised once into a grid of cells listing the faces
// that touch them; a query tests those faces exactly.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "body/body_model.h"

namespace d3p {

struct SurfacePoint {
  int face = -1;
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();  // of the face's corners, summing to 1
};

class ChartLookup {
 public:
  // `cells` per side of each chart's UV square.
  explicit ChartLookup(const BodyModel& model, int cells = 64);
  // nullopt when (chart, u, v) lies on no face (outside the chart's UV islands).
  std::optional<SurfacePoint> Find(int chart, const Eigen::Vector2d& uv) const;

 private:
  int cells_;
  std::vector<std::array<Eigen::Vector2d, 3>> corner_uvs_;  // per face
  // Per chart and cell, the faces whose UV bounding box touches it (CSR).
  std::vector<std::vector<int>> cell_start_;  // [chart] cells² + 1
  std::vector<std::vector<int>> cell_faces_;  // [chart]
};

}  // namespace d3p
