#pragma once

// How smooth a body's skin is, in the two figures a person's eye reads as
// creases, shelves and boxes (docs/body_model.md, "Surface quality"):
// - the dihedral angle at each edge (0° flat, 180° folded back onto
//   itself), per group of charts;
// - the sharpest turn of the torso's horizontal section in any 3 cm of its
//   outline, at fixed fractions of stature: a round chest turns little in
//   3 cm, a box's corner nearly 90°, a shelf more.
// Folded skin (a torso or limb edge past kFoldedDihedralDegrees) is a
// defect at any size. Hands, feet and head are reported, not held to the
// aims: MakeHuman's own ears, lips and toes have edges past 120°.

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "body/body_model.h"

namespace d3p {

// The aims every body of the shape space meets: torso and limb edges at
// most 100° (99.9% of them at most 70°), torso sections turning at most 90°
// in any 3 cm. MakeHuman's base mesh: 91° and 65°, sections 42–56°.
struct SurfaceAims {
  double max_dihedral_degrees = 100;
  double dihedral_p999_degrees = 70;
  double max_section_turn_degrees = 90;
};

inline constexpr double kFoldedDihedralDegrees = 120;
inline constexpr double kSectionTurnWindow = 0.03;                           // m of outline
inline constexpr std::array<double, 3> kSectionLevels = {0.64, 0.68, 0.72};  // of stature

enum class ChartGroup { kTorso, kArms, kLegs, kHands, kFeet, kHead };
inline constexpr int kNumChartGroups = 6;
ChartGroup ChartGroupOf(int chart);
const char* ChartGroupName(ChartGroup group);
// Per triangle of `model`: whether it is in the torso, arms or legs (the
// groups the surface aims hold for).
std::vector<bool> TorsoAndLimbTriangles(const BodyModel& model);

struct DihedralStats {
  int edges = 0;
  double max_degrees = 0, p999_degrees = 0;
  int folded = 0;  // edges past kFoldedDihedralDegrees
  Eigen::Vector3d worst_edge_midpoint = Eigen::Vector3d::Zero();
};

struct SurfaceQuality {
  // Per ChartGroup; an edge counts in a group when both its triangles do.
  std::array<DihedralStats, kNumChartGroups> groups;
  DihedralStats torso_and_limbs;  // edges whose two triangles are torso, arm or leg
  std::array<double, kSectionLevels.size()> section_turn_degrees{};

  int FoldedEdges() const;  // of the torso and limbs
  // Whether `aims` hold; `why` (optional) names the first that does not.
  bool Meets(const SurfaceAims& aims, std::string* why = nullptr) const;
  std::string BriefReport() const;  // a few lines
};

// The lowest and highest of `vertices`' heights (z): floor and top.
std::pair<double, double> HeightRange(const std::vector<Eigen::Vector3d>& vertices);

// Of `model`'s triangles at `vertices` (its rest vertices or any shape's,
// same topology). Stature: the vertices' height range.
SurfaceQuality MeasureSurfaceQuality(const BodyModel& model,
                                     const std::vector<Eigen::Vector3d>& vertices);

// The surface of a body with one shape parameter away from the mean.
struct DirectionSurface {
  std::string name;
  bool is_shape_direction = true;  // β; false: an α bone scale
  double sigmas = 0;               // its value in σ
  SurfaceQuality quality;
};

// Every α and β of `model` at −sigmas and +sigmas σ, the others at zero, at
// rest; a β with female and male values at those two instead (the sexes:
// its σ is the population's spread about the mix, and ±3σ lies beyond either
// sex). α scale bones through the skinning, β move the skin.
std::vector<DirectionSurface> MeasureDirectionSurfaces(const BodyModel& model, double sigmas);

// Whether every direction (α and β) meets `aims`; `why` names the first that does not.
bool ShapeDirectionsMeet(const std::vector<DirectionSurface>& surfaces, const SurfaceAims& aims,
                         std::string* why = nullptr);

// One line per entry: name, σ, largest and 99.9th-percentile dihedral, the three section turns.
std::string DirectionSurfaceTable(const std::vector<DirectionSurface>& surfaces);

// The sharpest net turn (degrees) in any `window` of arc length along the
// horizontal section at height z of the triangles with include[t], each
// piece of the section followed along its edges.
double SharpestSectionTurn(const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<std::array<int, 3>>& triangles,
                           const std::vector<bool>& include, double z, double window);

}  // namespace d3p
