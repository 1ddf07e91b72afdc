#include "body/body_model.h"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {

const std::array<std::array<int, 2>, kNumLimbs>& LimbKeypoints() {
  static const std::array<std::array<int, 2>, kNumLimbs> limbs = {{{1, 2},
                                                                   {2, 3},
                                                                   {3, 4},
                                                                   {1, 5},
                                                                   {5, 6},
                                                                   {6, 7},
                                                                   {1, 8},
                                                                   {8, 9},
                                                                   {9, 10},
                                                                   {1, 11},
                                                                   {11, 12},
                                                                   {12, 13},
                                                                   {1, 0},
                                                                   {0, 14},
                                                                   {14, 16},
                                                                   {0, 15},
                                                                   {15, 17}}};
  return limbs;
}

std::string_view ChartName(int chart) {
  static const std::array<std::string_view, kNumCharts + 1> names = {"background",
                                                                     "torso back",
                                                                     "torso front",
                                                                     "right hand",
                                                                     "left hand",
                                                                     "left foot",
                                                                     "right foot",
                                                                     "right upper leg back",
                                                                     "left upper leg back",
                                                                     "right upper leg front",
                                                                     "left upper leg front",
                                                                     "right lower leg back",
                                                                     "left lower leg back",
                                                                     "right lower leg front",
                                                                     "left lower leg front",
                                                                     "left upper arm front",
                                                                     "right upper arm front",
                                                                     "left upper arm back",
                                                                     "right upper arm back",
                                                                     "left lower arm front",
                                                                     "right lower arm front",
                                                                     "left lower arm back",
                                                                     "right lower arm back",
                                                                     "head right",
                                                                     "head left"};
  D3P_REQUIRE(chart >= 0 && chart <= kNumCharts) << "chart " << chart;
  return names[chart];
}

int FlippedChart(int chart) {
  static constexpr std::array<int, kNumCharts + 1> flip = {
      0, 1, 2, 4, 3, 6, 5, 8, 7, 10, 9, 12, 11, 14, 13, 16, 15, 18, 17, 20, 19, 22, 21, 24, 23};
  D3P_REQUIRE(chart >= 0 && chart <= kNumCharts) << "chart " << chart;
  return flip[chart];
}

int BodyModel::FindLandmark(std::string_view name) const {
  for (size_t i = 0; i < landmarks.size(); ++i) {
    if (landmarks[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int BodyModel::LandmarkVertex(std::string_view name) const {
  const int i = FindLandmark(name);
  if (i < 0)
    throw Error("body model '" + this->name + "' has no landmark '" + std::string(name) + "'");
  return landmarks[i].vertex;
}

namespace {
template <size_t N>
int FindParameter(const std::array<ShapeParameter, N>& table, std::string_view name) {
  for (size_t k = 0; k < N; ++k) {
    if (table[k].name == name) return static_cast<int>(k);
  }
  return -1;
}
template <size_t N>
int ParameterIndex(const std::array<ShapeParameter, N>& table, std::string_view name,
                   const char* kind, const std::string& model) {
  const int k = FindParameter(table, name);
  if (k >= 0) return k;
  throw Error("body model '" + model + "' has no " + kind + " direction '" + std::string(name) +
              "'");
}
}  // namespace

int BodyModel::AlphaIndex(std::string_view name) const {
  return ParameterIndex(alpha, name, "alpha", this->name);
}
int BodyModel::BetaIndex(std::string_view name) const {
  return ParameterIndex(beta, name, "beta", this->name);
}
int BodyModel::FindAlpha(std::string_view name) const { return FindParameter(alpha, name); }
int BodyModel::FindBeta(std::string_view name) const { return FindParameter(beta, name); }
int BodyModel::SexDirection() const {
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (beta[k].HasSexValues()) return k;
  }
  return -1;
}

bool BodyModel::Check(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  const Skeleton& skeleton = Skeleton::Default();
  if (static_cast<int>(rest.joint_positions.size()) != skeleton.num_joints()) {
    return fail(std::to_string(rest.joint_positions.size()) + " rest joints, the skeleton has " +
                std::to_string(skeleton.num_joints()));
  }
  for (const Eigen::Vector3d& p : rest.joint_positions) {
    if (!p.allFinite()) return fail("a rest joint is not finite");
  }
  std::string mesh_why;
  if (!mesh.Check(skeleton.num_joints(), &mesh_why)) return fail(mesh_why);
  const int n = num_vertices();
  if (corner_uvs.size() != triangles.size() || triangle_charts.size() != triangles.size()) {
    return fail(std::to_string(triangles.size()) + " triangles but " +
                std::to_string(corner_uvs.size()) + " UV triples and " +
                std::to_string(triangle_charts.size()) + " charts");
  }
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= n)
        return fail("triangle " + std::to_string(t) + ": vertex " + std::to_string(tri[k]));
      const Eigen::Vector2f& uv = corner_uvs[t][k];
      if (!(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1)) {
        return fail("triangle " + std::to_string(t) + ": UV (" + FormatDouble(uv.x()) + ", " +
                    FormatDouble(uv.y()) + ") outside [0,1]");
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
      return fail("triangle " + std::to_string(t) + " is degenerate");
    if (triangle_charts[t] < 1 || triangle_charts[t] > kNumCharts) {
      return fail("triangle " + std::to_string(t) + ": chart " +
                  std::to_string(triangle_charts[t]));
    }
  }
  for (const ShapeParameter& p : alpha) {
    if (!(p.sigma > 0) || !std::isfinite(p.sigma))
      return fail("alpha '" + p.name + "': sigma " + FormatDouble(p.sigma));
  }
  for (const ShapeParameter& p : beta) {
    if (!(p.sigma > 0) || !std::isfinite(p.sigma))
      return fail("beta '" + p.name + "': sigma " + FormatDouble(p.sigma));
  }
  for (const auto& [name, offset] : measurement_offsets_mm) {
    if (!IsValidMeasurementOffset(offset))
      return fail("measurement offset '" + name + "': " + FormatDouble(offset) + " mm");
  }
  for (const auto& [name, slopes] : measurement_offset_slopes_mm) {
    for (const auto& [beta_name, slope] : slopes) {
      if (FindBeta(beta_name) < 0)
        return fail("measurement offset slope '" + name + "': no beta '" + beta_name + "'");
      if (!IsValidMeasurementOffset(slope))
        return fail("measurement offset slope '" + name + "." + beta_name +
                    "': " + FormatDouble(slope) + " mm");
    }
  }
  for (const Landmark& l : landmarks) {
    if (l.vertex < 0 || l.vertex >= n)
      return fail("landmark '" + l.name + "': vertex " + std::to_string(l.vertex));
  }
  for (int k = 0; k < kNumKeypoints; ++k) {
    const KeypointDefinition& d = keypoints[k];
    double sum = 0;
    for (const auto& [j, w] : d.joints) {
      if (j < 0 || j >= skeleton.num_joints())
        return fail("keypoint " + std::string(KeypointNames()[k]) + ": joint " + std::to_string(j));
      sum += w;
    }
    for (const auto& [v, w] : d.vertices) {
      if (v < 0 || v >= n)
        return fail("keypoint " + std::string(KeypointNames()[k]) + ": vertex " +
                    std::to_string(v));
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-9) {
      return fail("keypoint " + std::string(KeypointNames()[k]) + ": weights sum to " +
                  FormatDouble(sum));
    }
  }
  return true;
}

}  // namespace d3p
