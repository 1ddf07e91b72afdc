#pragma once

// The parametric body model H(α, β, θ) of docs/body_model.md:
// a skinned triangle mesh on the 45-DOF skeleton, with 8 bone-scale groups α,
// 28 local vertex-offset directions β, 24 DensePose charts with per-corner
// UVs, named surface landmarks, and the 18 COCO keypoints defined on joints and
// landmarks. Loaded from and saved to the `.d3pbody` file (docs/formats.md).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "body/skeleton.h"
#include "body/skinning.h"
#include "core/keypoints.h"  // kNumKeypoints, KeypointNames()

namespace d3p {

inline constexpr int kNumLimbs = 17;
inline constexpr int kNumCharts = 24;
inline constexpr double kMaxMeasurementOffsetMm = 500;  // BodyModel::measurement_offsets_mm
inline bool IsValidMeasurementOffset(double mm) {
  return std::isfinite(mm) && std::abs(mm) <= kMaxMeasurementOffsetMm;
}

// The 24 DensePose charts (I in IUV images; docs/body_model.md, "Charts and
// UVs"); 0 is the background. Left and right are the subject's.
enum DensePoseChart : int {
  kChartBackground = 0,
  kChartTorsoBack,
  kChartTorsoFront,
  kChartRightHand,
  kChartLeftHand,
  kChartLeftFoot,
  kChartRightFoot,
  kChartRightUpperLegBack,
  kChartLeftUpperLegBack,
  kChartRightUpperLegFront,
  kChartLeftUpperLegFront,
  kChartRightLowerLegBack,
  kChartLeftLowerLegBack,
  kChartRightLowerLegFront,
  kChartLeftLowerLegFront,
  kChartLeftUpperArmFront,
  kChartRightUpperArmFront,
  kChartLeftUpperArmBack,
  kChartRightUpperArmBack,
  kChartLeftLowerArmFront,
  kChartRightLowerArmFront,
  kChartLeftLowerArmBack,
  kChartRightLowerArmBack,
  kChartHeadRight,
  kChartHeadLeft,
};
static_assert(kChartHeadLeft == kNumCharts);

// Groups of charts, by body part.
constexpr bool IsTorsoChart(int c) { return c == kChartTorsoBack || c == kChartTorsoFront; }
constexpr bool IsHeadChart(int c) { return c == kChartHeadRight || c == kChartHeadLeft; }
constexpr bool IsHandChart(int c) { return c == kChartRightHand || c == kChartLeftHand; }
constexpr bool IsUpperArmChart(int c) {
  return c >= kChartLeftUpperArmFront && c <= kChartRightUpperArmBack;
}
constexpr bool IsLowerArmChart(int c) {
  return c >= kChartLeftLowerArmFront && c <= kChartRightLowerArmBack;
}
constexpr bool IsArmOrHandChart(int c) {
  return IsHandChart(c) || IsUpperArmChart(c) || IsLowerArmChart(c);
}
constexpr bool IsUpperLegChart(int c) {
  return c >= kChartRightUpperLegBack && c <= kChartLeftUpperLegFront;
}
// The 17 limbs as (from, to) keypoint indices, in the order of
// docs/body_model.md ("Keypoints and limbs"); a limb's direction is the unit
// vector from its first keypoint to its second.
const std::array<std::array<int, 2>, kNumLimbs>& LimbKeypoints();
// "torso back", ..., "head left" for charts 1..24 (index 0: "background").
std::string_view ChartName(int chart);
// The chart seen in a horizontally flipped image (the flip map of
// docs/body_model.md, "Charts and UVs"), 0..24.
int FlippedChart(int chart);

// A named parameter of the shape space with its documented 1σ.
struct ShapeParameter {
  std::string name;
  std::string description;
  double sigma = 0;  // α: relative scale; β: units of the direction (1 = its offsets)
  // The values a woman and a man take, for a direction that tells the sexes
  // apart (the default model's "sex"); equal (0) for every other.
  double female = 0, male = 0;
  bool HasSexValues() const { return female != male; }
};

// A point of the skin, fixed to a rest vertex.
struct Landmark {
  std::string name;
  int vertex = -1;
};

// A keypoint is a weighted sum of skeleton joints and landmark vertices
// (weights sum to 1): e.g. the left wrist is the joint, the nose a vertex.
struct KeypointDefinition {
  std::vector<std::pair<int, double>> joints;    // (joint, weight)
  std::vector<std::pair<int, double>> vertices;  // (vertex, weight)
};

struct BodyModel {
  std::string name;                           // e.g. "d3p-default"
  std::string provenance;                     // how the model was made (command, data, seed)
  SkeletonRest rest;                          // Skeleton::Default()'s joints at rest, α = β = 0
  SkinnedMesh mesh;                           // rest vertices, weights, β basis
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uvs;  // per triangle corner, in [0,1]²
  std::vector<std::uint8_t> triangle_charts;               // 1..24
  std::array<ShapeParameter, kNumBoneScales> alpha;
  std::array<ShapeParameter, kNumShapeOffsets> beta;
  std::vector<Landmark> landmarks;
  std::array<KeypointDefinition, kNumKeypoints> keypoints;
  // What a survey instrument reads beyond the mesh's own measure, mm, by
  // measurement name (ANSUR II columns): the posture and anatomy the mesh
  // does not carry (docs/measurements.md, "Readings"). Absent names read 0.
  std::map<std::string, double> measurement_offsets_mm;
  // How an offset changes along a β direction, mm per unit of β, by
  // measurement then β name: reading = mesh + offset + Σ slope·β. The
  // default model's readings differ by sex this way.
  std::map<std::string, std::map<std::string, double>> measurement_offset_slopes_mm;

  int num_vertices() const { return mesh.num_vertices(); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }
  int FindLandmark(std::string_view name) const;  // −1 when absent
  // The index of the α or β direction of that name; throws d3p::Error naming
  // the model and the name when there is none.
  int AlphaIndex(std::string_view name) const;
  int BetaIndex(std::string_view name) const;
  int FindAlpha(std::string_view name) const;  // −1 when absent
  int FindBeta(std::string_view name) const;   // −1 when absent
  // The β with female and male values (the sex), −1 when the model has none.
  int SexDirection() const;
  // The landmark's vertex; throws d3p::Error naming the landmark when absent.
  int LandmarkVertex(std::string_view name) const;
  // Consistent sizes and indices, finite numbers, charts in 1..24, UVs in
  // [0,1], keypoint weights summing to 1. `why` gets the first problem.
  bool Check(std::string* why) const;
};

}  // namespace d3p
