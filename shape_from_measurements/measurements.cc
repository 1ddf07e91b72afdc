#include "shape_from_measurements/measurements.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>
#include <map>
#include <mutex>
#include <numeric>
#include <queue>
#include <set>
#include <unordered_map>

#include "body/mesh_topology.h"
#include "body/skeleton.h"
#include "core/error.h"
#include "body/section_geometry.h"
#include "core/ansur.h"

namespace d3p {
namespace {

using MT = MeasurementType;

constexpr std::array<MeasurementInfo, kNumMeasurements> kMeasurements = {{
    {"stature", MT::kHeight, 1409, 1980, "top of the head (vertex) above the floor"},
    {"acromialheight", MT::kHeight, 1115, 1654, "acromion (top outer edge of the shoulder)"},
    {"axillaheight", MT::kHeight, 1038, 1531, "axilla: the posterior point of the trunk/upper-arm seam at the population's mean height ratio"},
    {"cervicaleheight", MT::kHeight, 1184, 1718, "cervicale (C7): back midline at the population's mean height ratio"},
    {"chestheight", MT::kHeight, 984, 1496, "bust point"},
    {"crotchheight", MT::kHeight, 610, 1031, "crotch (lowest midline point of the trunk)"},
    {"iliocristaleheight", MT::kHeight, 816, 1253, "iliocristale: most lateral point of the flank at the population's mean height ratio"},
    {"kneeheightmidpatella", MT::kHeight, 346, 612, "mid-patella (front of the knee at the knee joint)"},
    {"lateralmalleolusheight", MT::kHeight, 43, 93, "lateral malleolus (outer ankle bone at the ankle joint)"},
    {"suprasternaleheight", MT::kHeight, 1131, 1640, "suprasternale: front midline at the population's mean height ratio"},
    {"tenthribheight", MT::kHeight, 868, 1305, "tenth rib: most lateral point of the flank at the population's mean height ratio"},
    {"trochanterionheight", MT::kHeight, 660, 1090, "trochanterion: most lateral point of the hip at the population's mean height ratio"},
    {"waistheightomphalion", MT::kHeight, 805, 1245, "omphalion (navel)"},
    {"wristheight", MT::kHeight, 672, 1009, "stylion with the arm hanging straight down: acromion height less acromion-radiale-stylion"},
    {"headcircumference", MT::kGirth, 500, 635, "head, horizontal, 2 cm above the eyes"},
    {"neckcircumference", MT::kGirth, 280, 514, "neck, perpendicular to its axis, 35% of the way from the neck base (front) to nose height; the section's curves round the neck"},
    {"neckcircumferencebase", MT::kGirth, 321, 545, "neck base: the plane through the template's neck-base ring at back and front midline; the section's curves round the neck"},
    {"shouldercircumference", MT::kGirth, 858, 1413, "trunk and upper arms, horizontal, 5 cm below the acromion"},
    {"chestcircumference", MT::kGirth, 726, 1469, "trunk, horizontal, at the bust point"},
    {"waistcircumference", MT::kGirth, 611, 1379, "trunk, horizontal, at the omphalion"},
    {"buttockcircumference", MT::kGirth, 737, 1341, "trunk and thighs, horizontal, at the buttock point"},
    {"thighcircumference", MT::kGirth, 412, 868, "left thigh, horizontal, 2 cm below the crotch"},
    {"lowerthighcircumference", MT::kGirth, 290, 600, "left thigh, horizontal, 8 cm above mid-patella"},
    {"calfcircumference", MT::kGirth, 266, 523, "left calf, horizontal, at the level of its largest girth at rest"},
    {"anklecircumference", MT::kGirth, 156, 293, "left ankle, horizontal, at the level of its smallest girth above the malleolus at rest"},
    {"wristcircumference", MT::kGirth, 134, 212, "left wrist, perpendicular to the forearm, at the stylion"},
    {"verticaltrunkcircumferenceusa", MT::kGirth, 1342, 1966, "trunk, in the plane through mid-shoulder and crotch that holds the front-back axis"},
    {"acromionradialelength", MT::kLength, 249, 393, "acromion to radiale, straight"},
    {"radialestylionlength", MT::kLength, 169, 328, "radiale to stylion, straight"},
    {"shoulderelbowlength", MT::kLength, 271, 423, "acromion to the olecranon tip along the upper arm, elbow flexed 90°"},
    {"shoulderlength", MT::kLength, 108, 185, "side of the neck base to acromion, over the skin"},
    {"sleevelengthspinewrist", MT::kLength, 636, 1043, "cervicale to acromion over the skin, to the olecranon tip, to the stylion with the elbow fully flexed (150°)"},
    {"sleeveoutseam", MT::kLength, 410, 709, "acromion to radiale to stylion, straight segments"},
    {"waistbacklength", MT::kLength, 345, 598, "cervicale down the back midline to the omphalion level, a taut tape"},
    {"crotchlengthomphalion", MT::kLength, 473, 799, "omphalion through the crotch to the back at omphalion level, a taut tape"},
    {"crotchlengthposterioromphalion", MT::kLength, 247, 468, "crotch to the back at omphalion level, a taut tape"},
    {"biacromialbreadth", MT::kBreadth, 283, 484, "acromion to acromion, straight"},
    {"bideltoidbreadth", MT::kBreadth, 358, 637, "side-to-side extent of the shoulder girth's section"},
    {"chestbreadth", MT::kBreadth, 213, 363, "side-to-side extent of the chest section"},
    {"chestdepth", MT::kBreadth, 171, 383, "front-to-back extent of the chest section"},
    {"hipbreadth", MT::kBreadth, 264, 473, "side-to-side extent of the trunk and thighs at the trochanterion"},
    {"waistbreadth", MT::kBreadth, 211, 459, "side-to-side extent of the waist section"},
    {"waistdepth", MT::kBreadth, 145, 406, "front-to-back extent of the waist section"},
    {"buttockdepth", MT::kBreadth, 171, 349, "front-to-back extent of the buttock section"},
}};

// A measurement's index by name, at compile time (Measure() runs in the fit's inner loop).
consteval int Index(std::string_view name) {
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (name == kMeasurements[i].name) return i;
  }
  throw "unknown measurement";
}

// Internal landmark slots.
enum Landmark {
  kHeadVertex, kAcromion, kRightAcromion, kAxilla, kCervicale, kBust, kCrotch, kIliocristale, kPatella, kMalleolus,
  kSuprasternale, kTenthRib, kTrochanterion, kOmphalion, kStylion, kRadiale, kButtock, kNeckSide, kBackWaist, kOlecranon,
  kEye, kNose, kNeckBaseBack, kNeckBaseFront, kNumLandmarkSlots
};
// Measuring planes.
enum PlaneId {
  kHeadPlane, kNeckPlane, kNeckBasePlane, kShoulderPlane, kChestPlane, kWaistPlane, kButtockPlane, kThighPlane,
  kLowerThighPlane, kCalfPlane, kAnklePlane, kWristPlane, kVerticalTrunkPlane, kHipPlane, kNumPlanes
};
static_assert(BodyMeasurer::kPlanes == kNumPlanes);

// The girth each plane measures (−1: the plane serves only calipers).
constexpr int kGirthOfPlane[kNumPlanes] = {
    Index("headcircumference"),       Index("neckcircumference"),    Index("neckcircumferencebase"),
    Index("shouldercircumference"),   Index("chestcircumference"),   Index("waistcircumference"),
    Index("buttockcircumference"),    Index("thighcircumference"),   Index("lowerthighcircumference"),
    Index("calfcircumference"),       Index("anklecircumference"),   Index("wristcircumference"),
    Index("verticaltrunkcircumferenceusa"), -1};
// The planes whose sections' extents give breadths and depths.
constexpr bool IsCaliperPlane(int p) {
  return p == kShoulderPlane || p == kChestPlane || p == kWaistPlane || p == kButtockPlane || p == kHipPlane;
}
enum Chain { kNeckToAcromion, kCervicaleToAcromion, kCervicaleToBackWaist, kOmphalionToCrotch, kCrotchToBackWaist, kNumChains };
enum JointSlot { kShoulderJoint, kElbowJoint, kWristJoint, kNeckJoint, kHeadTopJoint, kNumJointSlots };

bool IsTorso(int c) { return c == 1 || c == 2; }
bool IsHead(int c) { return c == 23 || c == 24; }
bool IsLeftUpperArm(int c) { return c == 15 || c == 17; }
bool IsLeftLowerArm(int c) { return c == 19 || c == 21; }
bool IsLeftUpperLeg(int c) { return c == 8 || c == 10; }
bool IsLeftLowerLeg(int c) { return c == 12 || c == 14; }
bool IsArmOrHand(int c) { return c == 3 || c == 4 || (c >= 15 && c <= 22); }

// Charts each plane's section may use.
bool PlaneChart(int plane, int c) {
  switch (plane) {
    case kHeadPlane: return IsHead(c);
    case kNeckPlane:
    case kNeckBasePlane: return IsTorso(c) || IsHead(c);
    case kShoulderPlane: return IsTorso(c) || (c >= 15 && c <= 18);
    case kChestPlane:
    case kWaistPlane: return IsTorso(c);
    case kVerticalTrunkPlane: return IsTorso(c) || (c >= 7 && c <= 10);  // the torso charts end above the crotch
    case kButtockPlane:
    case kHipPlane: return !IsArmOrHand(c);
    case kThighPlane: return IsLeftUpperLeg(c);
    case kLowerThighPlane: return IsLeftUpperLeg(c) || IsLeftLowerLeg(c);
    case kCalfPlane: return IsLeftLowerLeg(c);
    case kAnklePlane: return IsLeftLowerLeg(c) || c == 5;
    case kWristPlane: return IsLeftLowerArm(c) || c == 4;
    default: return false;
  }
}

// The elbow's flexion for the spine–wrist sleeve: fully flexed, the
// skeleton's limit (AAOS's normal maximum), as ANSUR's fist at the chin.
const double kSleeveElbowFlexion = 150 * M_PI / 180;

// Half-width of each plane's band of rest triangles (metres): wide enough for
// the plane to move with any shape inside the model's range, and for the
// skin to slide through it (the waist's: the flanks' slab, 2 cm per unit).
constexpr double kBand[kNumPlanes] = {0.012, 0.015, 0.045, 0.065, 0.035, 0.045, 0.015, 0.045, 0.025, 0.02, 0.02, 0.015, 0.055, 0.015};
// The widest bands (4 cm and more: neck base, shoulder, waist, thigh, vertical
// trunk) have a 2 cm band inside them, cut first: over 2,000 prior shapes
// (a fifth at twice the spread) its rim stayed put for 74% (vertical
// trunk) to 97% (thigh) of them, with 37–73% of the corners. Not the
// chest's, widened to 3.5 cm for a fold 3 cm above its plane at rest that
// no rim corner saw.
constexpr double kInnerBand = 0.02;

// How a section's curve crosses a band cell: entering through slot s, with
// bit k of `below` set where corner k lies below the plane, it leaves through
// `slot`; `curve` is 1 for the second curve of a saddle quad (corners
// alternating), which the q0–q2 diagonal splits as the quad's two triangles
// would: slots 0–1 and 2–3. A triangle repeats corner 0, so its slot 3 is never cut.
struct CellExit {
  unsigned char slot, curve;
};
constexpr std::array<std::array<CellExit, 4>, 16> kCellExits = [] {
  std::array<std::array<CellExit, 4>, 16> table{};
  for (int below = 0; below < 16; ++below) {
    auto cut = [&](int k) { return (below >> k & 1) != (below >> ((k + 1) & 3) & 1); };
    const bool saddle = below == 0b0101 || below == 0b1010;
    for (int s = 0; s < 4; ++s) {
      table[below][s] = {static_cast<unsigned char>(s), 0};  // slot s not cut: never asked
      if (!cut(s)) continue;
      if (saddle) {
        table[below][s] = {static_cast<unsigned char>(s ^ 1), static_cast<unsigned char>(s >> 1)};
        continue;
      }
      for (int k = 0; k < 4; ++k) {
        if (k != s && cut(k)) table[below][s].slot = static_cast<unsigned char>(k);
      }
    }
  }
  return table;
}();

// Shortest edge path between two vertices over the rest mesh (Dijkstra).
std::vector<int> ShortestEdgePath(const std::vector<Eigen::Vector3d>& v, const std::vector<std::vector<int>>& neighbours, int from, int to) {
  std::vector<double> distance(v.size(), 1e300);
  std::vector<int> previous(v.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  distance[from] = 0;
  queue.push({0, from});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > distance[i]) continue;
    if (i == to) break;
    for (int j : neighbours[i]) {
      const double nd = d + (v[j] - v[i]).norm();
      if (nd < distance[j]) {
        distance[j] = nd;
        previous[j] = i;
        queue.push({nd, j});
      }
    }
  }
  D3P_REQUIRE(previous[to] >= 0 || from == to) << "no skin path between vertices " << from << " and " << to;
  std::vector<int> path;
  for (int i = to; i >= 0; i = previous[i]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace

const std::array<MeasurementInfo, kNumMeasurements>& Measurements() { return kMeasurements; }

int FindMeasurement(std::string_view name) {
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (name == kMeasurements[i].name) return i;
  }
  return -1;
}

std::string MeasurementNameList() {
  std::string s;
  for (const auto& m : kMeasurements) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

BodyMeasurer::BodyMeasurer(const BodyModel& model, double band_scale) : model_(model) {
  D3P_REQUIRE(band_scale > 0) << "band scale " << band_scale;
  const std::vector<Eigen::Vector3d>& v = model.mesh.rest_vertices;
  const Triangles& triangles = model.triangles;
  // The cells the sections cut: each quad fan of one chart as its quad
  // (a tape passes by the centre vertices, which only subdivide the quads),
  // every other triangle as itself.
  {
    const QuadFans fans = FindQuadFans(static_cast<int>(v.size()), triangles, model.triangle_charts);
    for (size_t t = 0; t < triangles.size(); ++t) {
      const int q = fans.fan[t];
      if (q < 0) {
        cells_.push_back({triangles[t][0], triangles[t][1], triangles[t][2], triangles[t][0]});
      } else if (static_cast<int>(t) == fans.first_triangle[q]) {
        cells_.push_back(fans.quads[q]);
      } else {
        continue;
      }
      cell_chart_.push_back(model.triangle_charts[t]);
    }
  }
  const Skeleton& skeleton = Skeleton::Default();
  joints_.resize(kNumJointSlots);
  joints_[kShoulderJoint] = skeleton.FindJoint("left_shoulder");
  joints_[kElbowJoint] = skeleton.FindJoint("left_elbow");
  joints_[kWristJoint] = skeleton.FindJoint("left_wrist");
  joints_[kNeckJoint] = skeleton.FindJoint("neck");
  joints_[kHeadTopJoint] = skeleton.FindJoint("head_top");
  for (int j : joints_) D3P_REQUIRE(j >= 0) << "skeleton joint missing";
  std::vector<Eigen::Vector3d> rest_joints(model.rest.joint_positions.begin(), model.rest.joint_positions.end());

  // Per vertex: the charts of its triangles, and its neighbours.
  std::vector<std::uint32_t> vertex_charts(v.size(), 0);
  std::vector<std::vector<int>> neighbours(v.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      vertex_charts[a] |= 1u << model.triangle_charts[t];
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  }
  auto has_chart = [&](int i, auto&& predicate) {
    for (int c = 1; c <= kNumCharts; ++c) {
      if ((vertex_charts[i] >> c & 1) && predicate(c)) return true;
    }
    return false;
  };
  auto best = [&](auto&& score, auto&& allowed, const char* what) {
    int pick = -1;
    double top = -1e300;
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      if (!allowed(i)) continue;
      const double s = score(i);
      if (s > top) {
        top = s;
        pick = i;
      }
    }
    D3P_REQUIRE(pick >= 0) << "measurement landmark rule found no vertex: " << what;
    return pick;
  };

  landmarks_.assign(kNumLandmarkSlots, -1);
  landmarks_[kHeadVertex] = model.LandmarkVertex("head_vertex");
  landmarks_[kAcromion] = model.LandmarkVertex("left_acromion");
  landmarks_[kRightAcromion] = model.LandmarkVertex("right_acromion");
  landmarks_[kBust] = model.LandmarkVertex("bust_point");
  landmarks_[kCrotch] = model.LandmarkVertex("crotch");
  landmarks_[kPatella] = model.LandmarkVertex("left_mid_patella");
  landmarks_[kMalleolus] = model.LandmarkVertex("left_lateral_malleolus");
  landmarks_[kOmphalion] = model.LandmarkVertex("omphalion");
  landmarks_[kStylion] = model.LandmarkVertex("left_stylion");
  landmarks_[kRadiale] = model.LandmarkVertex("left_radiale");
  landmarks_[kButtock] = model.LandmarkVertex("buttock_point");
  landmarks_[kEye] = model.LandmarkVertex("left_eye");
  // The template's neck-base ring (where the neck joins the trunk all round)
  // carries the neck girths' planes; C7 and the sternal notch lie off it.
  landmarks_[kNeckBaseBack] = model.LandmarkVertex("cervicale");
  landmarks_[kNeckBaseFront] = model.LandmarkVertex("suprasternale");
  landmarks_[kNose] = model.LandmarkVertex("nose_tip");
  // Landmarks the model file does not name, or names where the template's
  // proportions are not the population's, by rules on the rest mesh (left
  // side: +y). Landmarks without a sharp feature on the template (C7, the
  // sternal notch, the tenth rib, the iliac crest, the trochanter, the
  // posterior axillary fold) sit on their anatomical curve at the height the
  // pooled ANSUR II means put them relative to stature (AnsurMeanHeightRatio).
  const double floor_z = [&] {
    double z = 1e300;
    for (const auto& p : v) z = std::min(z, p.z());
    return z;
  }();
  const double stature = v[landmarks_[kHeadVertex]].z() - floor_z;
  auto mean_height = [&](const char* measurement) { return floor_z + AnsurMeanHeightRatio(measurement) * stature; };
  // The vertex of `allowed` nearest the height, scored by `score` among those within 3 mm of it.
  auto at_height = [&](double z, auto&& score, auto&& allowed, const char* what) {
    return best([&](int i) { return score(i) - 1e3 * std::max(0.0, std::abs(v[i].z() - z) - 0.003); }, allowed, what);
  };
  const double midline = 0.003;
  // C7 can sit where the neck is in the head charts; of the back midline at
  // its height, the neck's skin, not the skull's overhang behind it.
  const double neck_x = rest_joints[joints_[kNeckJoint]].x();
  landmarks_[kCervicale] = at_height(mean_height("cervicaleheight"), [&](int i) { return v[i].x(); },
                                     [&](int i) {
                                       return std::abs(v[i].y()) < midline && v[i].x() < neck_x && (has_chart(i, IsTorso) || has_chart(i, IsHead));
                                     },
                                     "cervicale");
  landmarks_[kSuprasternale] = at_height(mean_height("suprasternaleheight"), [&](int i) { return v[i].x(); },
                                         [&](int i) { return std::abs(v[i].y()) < midline && has_chart(i, IsTorso); }, "suprasternale");
  auto flank = [&](const char* measurement, auto&& charts) {
    return at_height(mean_height(measurement), [&](int i) { return v[i].y(); }, [&](int i) { return v[i].y() > 0 && has_chart(i, charts); },
                     measurement);
  };
  landmarks_[kTenthRib] = flank("tenthribheight", IsTorso);
  landmarks_[kIliocristale] = flank("iliocristaleheight", IsTorso);
  landmarks_[kTrochanterion] = flank("trochanterionheight", [](int c) { return IsTorso(c) || IsLeftUpperLeg(c); });
  landmarks_[kAxilla] = at_height(mean_height("axillaheight"), [&](int i) { return -v[i].x(); },
                                  [&](int i) { return v[i].y() > 0 && has_chart(i, IsTorso) && has_chart(i, IsLeftUpperArm); }, "axilla");
  const Eigen::Vector3d omphalion = v[landmarks_[kOmphalion]];
  landmarks_[kBackWaist] = best([&](int i) { return -v[i].x(); },
                                [&](int i) { return std::abs(v[i].y()) < midline && std::abs(v[i].z() - omphalion.z()) < 0.008 && has_chart(i, IsTorso); },
                                "back waist");
  {
    const Eigen::Vector3d el = rest_joints[joints_[kElbowJoint]], wr = rest_joints[joints_[kWristJoint]];
    const Eigen::Vector3d arm = (wr - el).normalized();
    landmarks_[kOlecranon] = best([&](int i) { return -v[i].x(); },
                                  [&](int i) { return std::abs(arm.dot(v[i] - el)) < 0.008 && (v[i] - el).norm() < 0.08; }, "olecranon");
  }
  // Calf and ankle levels: the largest and the smallest girth at rest between malleolus and knee.
  {
    const double z0 = v[landmarks_[kMalleolus]].z(), z1 = v[landmarks_[kPatella]].z();
    std::vector<int> shin_cells;
    for (size_t c = 0; c < cells_.size(); ++c) {
      if (IsLeftLowerLeg(cell_chart_[c])) shin_cells.push_back(static_cast<int>(c));
    }
    const Band shin = MakeBand(shin_cells, Eigen::Vector3d::UnitZ());
    double largest = -1, smallest = 1e300;
    Section section;
    std::vector<Eigen::Vector2d> hull;
    for (double f = 0.05; f <= 0.8; f += 0.01) {
      const Plane plane{Eigen::Vector3d(0, 0, z0 + f * (z1 - z0)), Eigen::Vector3d::UnitZ()};
      CutBand(shin, v, plane, &section);
      SectionHull(section, plane, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), &hull);
      const double g = HullPerimeter(hull);
      if (f >= 0.3 && g > largest) {
        largest = g;
        calf_level_ = f;
      }
      if (f <= 0.4 && g > 0 && g < smallest) {
        smallest = g;
        ankle_level_ = f;
      }
    }
  }
  // Side of the neck base: the trunk/head vertex on the neck-base plane
  // nearest the most lateral point of the section's curve round the neck
  // (not of the whole section, which reaches the shoulders where they rise
  // into the plane).
  whole_ = std::make_shared<WholeChartBands>();
  {
    landmarks_[kNeckSide] = landmarks_[kNeckBaseFront];  // provisional: Planes() reads it only for the vertical trunk plane
    rest_planes_ = Planes(v, rest_joints);
    const Plane& base = rest_planes_[kNeckBasePlane];  // the same plane with the final neck side
    Section section, around;
    CutBand(WholeChartBand(kNeckBasePlane), v, base, &section);
    const Eigen::Vector3d e1 = base.normal.unitOrthogonal(), e2 = base.normal.cross(e1);
    D3P_REQUIRE(CurvesAroundThePoint(section, base, e1, e2, &around)) << "the neck-base plane's section has no curve round the neck";
    const Eigen::Vector3d side = *std::max_element(around.points.begin(), around.points.end(),
                                                   [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.y() < b.y(); });
    landmarks_[kNeckSide] = best([&](int i) { return -(v[i] - side).norm(); },
                                 [&](int i) {
                                   return std::abs(base.normal.dot(v[i] - base.point)) < 0.005 && (has_chart(i, IsTorso) || has_chart(i, IsHead));
                                 },
                                 "neck side");
    rest_planes_ = Planes(v, rest_joints);
  }
  // Bands of cells near each measuring plane at rest.
  const double crotch_z = v[landmarks_[kCrotch]].z(), shoulder_rise = v[landmarks_[kAcromion]].z() - crotch_z;
  auto band_of = [&](int p, double width) {
    std::vector<int> band_cells, left_out;
    for (int cell : ChartCells(p)) {
      bool near = false;
      for (int k = 0; k < 4; ++k) {
        // The vertical trunk plane turns about the crotch as the shoulders
        // move: its band widens from a quarter at the crotch to all of it at
        // the shoulder (1,707 → 1,291 corners).
        const Eigen::Vector3d& q = v[cells_[cell][k]];
        const double taper = p == kVerticalTrunkPlane ? std::clamp(0.5 + (q.z() - crotch_z) / shoulder_rise, 0.5, 1.0) : 1.0;
        near |= std::abs(rest_planes_[p].normal.dot(q - rest_planes_[p].point)) < band_scale * width * taper;
      }
      (near ? band_cells : left_out).push_back(cell);
    }
    D3P_REQUIRE(!band_cells.empty()) << "measuring plane " << p << " cuts no cell of the rest mesh";
    Band band = MakeBand(band_cells, rest_planes_[p].normal);
    std::unordered_map<int, int> corner;
    for (size_t k = 0; k < band.vertices.size(); ++k) corner.emplace(band.vertices[k], static_cast<int>(k));
    std::set<int> rim;
    for (int cell : left_out) {
      for (int i : cells_[cell]) {
        if (auto it = corner.find(i); it != corner.end()) rim.insert(it->second);
      }
    }
    for (int k : rim) band.rim_side[k] = 1 | (rest_planes_[p].normal.dot(v[band.vertices[k]] - rest_planes_[p].point) < 0) << 1;
    // A boundary edge between two rim corners on one side at rest is cut
    // only when a rim corner has changed side, and then the band's section
    // is not used: no seed.
    std::erase_if(band.seeds, [&](const Band::Seed& seed) {
      const unsigned char a = band.rim_side[seed.a];
      return a != 0 && a == band.rim_side[seed.b];
    });
    return band;
  };
  bands_.resize(kNumPlanes);
  inner_bands_.resize(kNumPlanes);
  for (int p = 0; p < kNumPlanes; ++p) {
    bands_[p] = band_of(p, kBand[p]);
    if (kBand[p] >= 2 * kInnerBand) inner_bands_[p] = band_of(p, kInnerBand);
  }
  // Skin paths.
  chains_.resize(kNumChains);
  chains_[kNeckToAcromion] = ShortestEdgePath(v, neighbours, landmarks_[kNeckSide], landmarks_[kAcromion]);
  chains_[kCervicaleToAcromion] = ShortestEdgePath(v, neighbours, landmarks_[kCervicale], landmarks_[kAcromion]);
  chains_[kCervicaleToBackWaist] = ShortestEdgePath(v, neighbours, landmarks_[kCervicale], landmarks_[kBackWaist]);
  chains_[kOmphalionToCrotch] = ShortestEdgePath(v, neighbours, landmarks_[kOmphalion], landmarks_[kCrotch]);
  chains_[kCrotchToBackWaist] = ShortestEdgePath(v, neighbours, landmarks_[kCrotch], landmarks_[kBackWaist]);
  // The floor: any vertex within 2 cm of the lowest one at rest can be the lowest.
  for (int i = 0; i < static_cast<int>(v.size()); ++i) {
    if (v[i].z() < floor_z + 0.02) sole_.push_back(i);
  }
  // Every vertex Measure() reads.
  std::vector<bool> needed(v.size(), false);
  for (int i : landmarks_) needed[i] = true;
  for (int i : sole_) needed[i] = true;
  for (const auto& c : chains_) {
    for (int i : c) needed[i] = true;
  }
  for (const Band& b : bands_) {
    for (int i : b.vertices) needed[i] = true;
  }
  for (int i = 0; i < static_cast<int>(v.size()); ++i) {
    if (needed[i]) required_.push_back(i);
  }
}

struct BodyMeasurer::WholeChartBands {
  std::array<std::once_flag, kNumPlanes> once;
  std::array<Band, kNumPlanes> bands;
};

std::vector<int> BodyMeasurer::ChartCells(int p) const {
  const std::vector<Eigen::Vector3d>& v = model_.mesh.rest_vertices;
  std::vector<int> out;
  for (size_t c = 0; c < cells_.size(); ++c) {
    if (!PlaneChart(p, cell_chart_[c])) continue;
    // Planes of the head and neck also stay close to their point (the head
    // charts reach the shoulders' height nowhere, but the trunk does).
    if ((p == kNeckPlane || p == kNeckBasePlane || p == kWristPlane) && (v[cells_[c][0]] - rest_planes_[p].point).norm() >= 0.15) continue;
    out.push_back(static_cast<int>(c));
  }
  return out;
}

const BodyMeasurer::Band& BodyMeasurer::WholeChartBand(int p) const {
  std::call_once(whole_->once[p], [&] { whole_->bands[p] = MakeBand(ChartCells(p), rest_planes_[p].normal); });
  return whole_->bands[p];
}

BodyMeasurer::Band BodyMeasurer::MakeBand(const std::vector<int>& band_cells, const Eigen::Vector3d& across) const {
  // The cells in Morton order of their rest centroids (10 bits an axis over the band's box).
  const std::vector<Eigen::Vector3d>& rest = model_.mesh.rest_vertices;
  auto centroid = [&](int c) {
    const auto& q = cells_[c];
    return Eigen::Vector3d((rest[q[0]] + rest[q[1]] + rest[q[2]] + rest[q[3]]) / 4.0);
  };
  Eigen::Vector3d low = Eigen::Vector3d::Constant(1e300), high = -low;
  for (int c : band_cells) {
    low = low.cwiseMin(centroid(c));
    high = high.cwiseMax(centroid(c));
  }
  auto morton = [&](int c) {
    const Eigen::Vector3d f = (centroid(c) - low).cwiseQuotient((high - low).cwiseMax(1e-9)) * 1023.0;
    std::uint64_t code = 0;
    for (int bit = 9; bit >= 0; --bit) {
      for (int axis = 0; axis < 3; ++axis) code = code << 1 | ((static_cast<std::uint64_t>(f[axis]) >> bit) & 1);
    }
    return code;
  };
  std::vector<std::pair<std::uint64_t, int>> order;
  for (int c : band_cells) order.emplace_back(morton(c), c);
  std::sort(order.begin(), order.end());
  D3P_CHECK(order.size() < Band::kNone) << "a measuring band of " << order.size() << " cells";

  Band band;
  std::unordered_map<int, int> slot;  // mesh vertex → corner
  struct Edge {
    int a, b;                             // as the mesh's lowest-numbered cell on it runs it
    int first_cell;                       // that cell (numbered as cells_)
    int cells[2] = {-1, -1}, slots[2] = {0, 0};  // band cells on it, and its slot in each
  };
  std::vector<Edge> edges;
  std::map<std::pair<int, int>, int> edge_of_corners;  // corner pair (low, high) → edge
  auto corner = [&](int i) {
    const auto [it, added] = slot.emplace(i, static_cast<int>(band.vertices.size()));
    if (added) band.vertices.push_back(i);
    return it->second;
  };
  std::vector<std::array<int, 4>> cell_edges;  // −1: a triangle's repeated corner
  for (size_t t = 0; t < order.size(); ++t) {
    Band::Cell cell{};
    for (int k = 0; k < 4; ++k) {
      cell.corners[k] = static_cast<std::uint16_t>(corner(cells_[order[t].second][k]));
      cell.next[k] = Band::kNone;
    }
    const std::uint16_t* c = cell.corners;
    std::array<int, 4> mine;
    for (int k = 0; k < 4; ++k) {
      const int from = c[k], to = c[(k + 1) % 4];
      mine[k] = -1;
      if (from == to) continue;
      const auto [it, added] = edge_of_corners.emplace(std::make_pair(std::min(from, to), std::max(from, to)), static_cast<int>(edges.size()));
      if (added) edges.push_back({from, to, order[t].second});
      Edge& edge = edges[it->second];
      const int side = edge.cells[0] < 0 ? 0 : 1;
      D3P_REQUIRE(edge.cells[side] < 0) << "mesh edge between vertices " << band.vertices[from] << " and " << band.vertices[to]
                                      << " has more than two faces";
      edge.cells[side] = static_cast<int>(t);
      edge.slots[side] = k;
      if (order[t].second < edge.first_cell) {
        edge.a = from;
        edge.b = to;
        edge.first_cell = order[t].second;
      }
      mine[k] = it->second;
    }
    band.cells.push_back(cell);
    cell_edges.push_back(mine);
  }
  D3P_CHECK(band.vertices.size() < Band::kNone) << "a measuring band of " << band.vertices.size() << " corners";
  for (size_t t = 0; t < band.cells.size(); ++t) {
    Band::Cell& cell = band.cells[t];
    for (int k = 0; k < 4; ++k) {
      if (cell_edges[t][k] < 0) continue;
      const Edge& edge = edges[cell_edges[t][k]];
      const int side = edge.cells[0] == static_cast<int>(t) ? 1 : 0;
      cell.next[k] = edge.cells[side] < 0 ? Band::kNone : static_cast<std::uint16_t>(edge.cells[side]);
      cell.entry[k] = static_cast<unsigned char>(edge.slots[side]);
      if (edge.a != cell.corners[k]) cell.reversed |= 1 << k;
    }
  }
  // A spanning forest of the corners that prefers the edges lying along the
  // plane (Kruskal's, by their rise across it at rest), so that a curve
  // crosses few of its edges: each a seed the cut has to look at.
  const int n = static_cast<int>(band.vertices.size());
  std::vector<double> rise(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    rise[e] = std::abs(across.dot(rest[band.vertices[edges[e].b]] - rest[band.vertices[edges[e].a]]));
  }
  std::vector<size_t> by_rise(edges.size());
  std::iota(by_rise.begin(), by_rise.end(), size_t{0});
  std::stable_sort(by_rise.begin(), by_rise.end(), [&](size_t x, size_t y) { return rise[x] < rise[y]; });
  std::vector<int> tree(n);
  std::iota(tree.begin(), tree.end(), 0);
  auto root = [&](int k) {  // union–find with path halving (no recursion, however long a chain)
    while (tree[k] != k) k = tree[k] = tree[tree[k]];
    return k;
  };
  std::vector<std::vector<size_t>> forest(n);  // per corner, its forest edges
  for (size_t e : by_rise) {
    const int a = root(edges[e].a), b = root(edges[e].b);
    if (a == b) continue;
    tree[a] = b;
    forest[edges[e].a].push_back(e);
    forest[edges[e].b].push_back(e);
  }
  // Each tree hung from its lowest-numbered corner: a corner's parent and the seed of its edge to it.
  auto seed_of = [&](size_t e) { return Band::Seed{edges[e].a, edges[e].b, edges[e].cells[0], edges[e].slots[0]}; };
  band.parent.assign(n, -1);
  band.corner_seeds.resize(n);
  std::vector<int> stack;
  for (int r = 0; r < n; ++r) {
    if (band.parent[r] >= 0) continue;
    band.parent[r] = r;
    stack.assign(1, r);
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      for (size_t e : forest[k]) {
        const int other = edges[e].a == k ? edges[e].b : edges[e].a;
        if (band.parent[other] >= 0) continue;
        band.parent[other] = k;
        band.corner_seeds[other] = seed_of(e);
        stack.push_back(other);
      }
    }
  }
  // The band's boundary edges (every open curve ends on two).
  for (size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].cells[1] < 0) band.seeds.push_back(seed_of(e));
  }
  band.rim_side.assign(n, 0);
  return band;
}

bool BodyMeasurer::CutBand(const Band& band, const std::vector<Eigen::Vector3d>& v, const Plane& plane, Section* section) {
  // Which side of the plane each corner is on.
  thread_local std::vector<double> distance;
  thread_local std::vector<unsigned char> below;
  const size_t n = band.vertices.size();
  distance.resize(n);
  below.resize(n);
  double* d = distance.data();
  const int* corner = band.vertices.data();
  // The walks below go from cell to cell in chains of dependent loads; in
  // the fit, posing the vertices has just pushed the cells out of the
  // nearer caches. Fetched ahead now, they arrive during the corners' passes.
  const char* const cell_bytes = reinterpret_cast<const char*>(band.cells.data());
  for (size_t b = 0; b < band.cells.size() * sizeof(Band::Cell); b += 64) __builtin_prefetch(cell_bytes + b);
  // Two passes over the corners, without a branch per corner (about one in
  // ten is cut, in no pattern a predictor could learn): each one's distance
  // and side (no dependency from corner to corner), then whether a rim
  // corner changed side and the cut edges of the forest (to a corner's
  // parent) from the side bytes alone. Raw pointers, as the side bytes'
  // stores could alias the vectors' own.
  unsigned char* const side = below.data();
  const int* const parent = band.parent.data();
  const unsigned char* const rim = band.rim_side.data();
  const Band::Seed* const corner_seeds = band.corner_seeds.data();
  thread_local std::vector<const Band::Seed*> cut;
  cut.resize(n + band.seeds.size());
  const Band::Seed** const cuts = cut.data();
  size_t num_cut = 0;
  unsigned char moved = 0;
  const Eigen::Vector3d* const position = v.data();
  auto pass = [&](auto&& distance_of) {
    for (size_t k = 0; k < n; ++k) {
      const double dk = distance_of(position[corner[k]]);
      d[k] = dk;
      side[k] = dk < 0;
    }
  };
  if (plane.normal == Eigen::Vector3d::UnitZ()) {
    // Horizontal planes (most of them): the same numbers without the zero terms.
    const double z = plane.point.z();
    pass([z](const Eigen::Vector3d& p) { return p.z() - z; });
  } else {
    const Eigen::Vector3d normal = plane.normal, point = plane.point;
    pass([normal, point](const Eigen::Vector3d& p) { return normal.dot(p - point); });
  }
  for (size_t k = 0; k < n; ++k) {
    const unsigned char below_k = side[k];
    moved |= rim[k] & (below_k ^ rim[k] >> 1);
    cuts[num_cut] = corner_seeds + k;
    num_cut += below_k != side[parent[k]];
  }
  for (const Band::Seed& s : band.seeds) {
    cuts[num_cut] = &s;
    num_cut += side[s.a] != side[s.b];
  }
  // Each curve is followed from a seed through the cells, across the two
  // cut edges of each of its triangles, to where it closes or leaves the
  // band; its cells' curves are stamped so that its other seeds are passed over.
  const size_t num_cells = band.cells.size();
  thread_local std::vector<unsigned> stamp;
  thread_local unsigned generation = 0;
  if (stamp.size() < 2 * num_cells) stamp.resize(2 * num_cells, 0);
  if (++generation == 0) {
    std::fill(stamp.begin(), stamp.end(), 0);
    generation = 1;
  }
  const Band::Cell* cells = band.cells.data();
  // Where the plane cuts the edge from corner a to corner b (as interpolated).
  auto cut_point = [&](int a, int b) { return EdgeCut(v[corner[a]], v[corner[b]], d[a], d[b]); };
  // How a curve entering cell `c` through slot `s` goes on: chosen by table,
  // not branches (which way follows no pattern a predictor could learn).
  auto exit_of = [&](int c, int s) {
    const std::uint16_t* q = cells[c].corners;
    return kCellExits[side[q[0]] | side[q[1]] << 1 | side[q[2]] << 2 | side[q[3]] << 3][s];
  };
  // A walk along a curve: into cell t through slot s, then on through the
  // cells' other cut edges, each step writing a cut point to out[n++] (a
  // curve has a point per cell curve at most, two per cell).
  struct Walk {
    int t, s;
    Eigen::Vector3d* out;
    size_t n;
  };
  enum Step { kOn, kMet, kEnded };
  unsigned* const stamped = stamp.data();
  auto step = [&](Walk* w) {
    if (w->t == Band::kNone) return kEnded;  // out of the band
    const CellExit exit = exit_of(w->t, w->s);
    unsigned& mark = stamped[2 * w->t + exit.curve];
    if (mark == generation) {
      --w->n;  // into a cell curve the other walk (or this one) left: its cut point is there already
      return kMet;
    }
    mark = generation;
    const Band::Cell& cell = cells[w->t];
    const int from = cell.corners[exit.slot], to = cell.corners[(exit.slot + 1) & 3];
    const bool reversed = cell.reversed >> exit.slot & 1;
    w->out[w->n++] = cut_point(reversed ? to : from, reversed ? from : to);
    w->s = cell.entry[exit.slot];
    w->t = cell.next[exit.slot];
    return kOn;
  };
  section->points.clear();
  section->curve_start.clear();
  section->closed.clear();
  // Each curve is followed both ways from its seed at once (two chains of
  // dependent loads, which the processor overlaps) until the walks meet or
  // both leave the band; it is written from the end of the backward walk.
  // A closed curve then starts where the walks met rather than at the seed,
  // which changes no hull. A plane with a floor then drops the points below
  // it, splitting the curve where they were.
  const bool floored = plane.min_z > -1e300;
  thread_local std::vector<Eigen::Vector3d> forward, backward, curve;
  if (forward.size() < 2 * num_cells) {
    forward.resize(2 * num_cells);
    backward.resize(2 * num_cells);
  }
  std::vector<Eigen::Vector3d>* out = floored ? &curve : &section->points;
  for (size_t k = 0; k < num_cut; ++k) {
    const Band::Seed& seed = *cut[k];
    if (stamped[2 * seed.cell + exit_of(seed.cell, seed.slot).curve] == generation) continue;
    const Band::Cell& first = cells[seed.cell];
    Walk ahead{seed.cell, seed.slot, forward.data(), 0}, back{first.next[seed.slot], first.entry[seed.slot], backward.data(), 0};
    Step a = kOn, b = kOn;
    while (a == kOn || b == kOn) {
      if (a == kOn) a = step(&ahead);
      if (a == kMet) break;
      if (b == kOn) b = step(&back);
      if (b == kMet) break;
    }
    const bool closed = a == kMet || b == kMet;
    const size_t start = floored ? 0 : out->size();
    if (floored) out->clear();
    out->insert(out->end(), std::make_reverse_iterator(backward.data() + back.n), std::make_reverse_iterator(backward.data()));
    out->push_back(cut_point(seed.a, seed.b));
    out->insert(out->end(), forward.data(), forward.data() + ahead.n);
    if (!floored) {
      section->curve_start.push_back(static_cast<int>(start));
      section->closed.push_back(closed);
      continue;
    }
    const size_t curves = section->curve_start.size();
    bool open = false;
    for (const Eigen::Vector3d& q : curve) {
      if (q.z() < plane.min_z) {
        open = false;
        continue;
      }
      if (!open) section->curve_start.push_back(static_cast<int>(section->points.size()));
      open = true;
      section->points.push_back(q);
    }
    // A closed curve stays closed unless the floor cut it.
    section->closed.resize(section->curve_start.size(), closed && section->curve_start.size() == curves + 1);
  }
  section->curve_start.push_back(static_cast<int>(section->points.size()));
  return !moved;
}

bool BodyMeasurer::CurvesAroundThePoint(const Section& section, const Plane& plane, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                        Section* around) {
  around->points.clear();
  around->curve_start.clear();
  around->closed.clear();
  auto flat = [&](const Eigen::Vector3d& q) { return Eigen::Vector2d(e1.dot(q - plane.point), e2.dot(q - plane.point)); };
  for (size_t c = 0; c + 1 < section.curve_start.size(); ++c) {
    if (!section.closed[c]) continue;
    // Its winding number about the point: signed crossings of the ray along e1.
    const int begin = section.curve_start[c], end = section.curve_start[c + 1];
    int winding = 0;
    for (int i = begin; i < end; ++i) {
      const Eigen::Vector2d a = flat(section.points[i]), b = flat(section.points[i + 1 < end ? i + 1 : begin]);
      const double side = a.x() * b.y() - a.y() * b.x();  // > 0: the origin is left of a → b
      if (a.y() <= 0 && b.y() > 0 && side > 0) ++winding;
      if (a.y() > 0 && b.y() <= 0 && side < 0) --winding;
    }
    if (winding == 0) continue;
    around->curve_start.push_back(static_cast<int>(around->points.size()));
    around->closed.push_back(1);
    around->points.insert(around->points.end(), section.points.begin() + begin, section.points.begin() + end);
  }
  if (around->points.empty()) return false;
  around->curve_start.push_back(static_cast<int>(around->points.size()));
  return true;
}

void BodyMeasurer::SectionHull(const Section& section, const Plane& plane, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                               std::vector<Eigen::Vector2d>* hull) {
  thread_local std::vector<Eigen::Vector2d> flat, scratch, merged, passed_over;
  flat.resize(section.points.size());
  for (size_t k = 0; k < flat.size(); ++k) {
    const Eigen::Vector3d q = section.points[k] - plane.point;
    flat[k] = {e1.dot(q), e2.dot(q)};
  }
  const size_t curves = section.curve_start.size() - 1;
  std::vector<Eigen::Vector2d>* out = curves == 1 ? hull : &merged;
  out->clear();
  passed_over.clear();
  for (size_t c = 0; c < curves; ++c) {
    AppendPolylineHull(flat.data() + section.curve_start[c], section.curve_start[c + 1] - section.curve_start[c], out, &scratch,
                       &passed_over);
  }
  // Several curves: the hull of their hulls.
  if (curves != 1) ConvexHullInto(&merged, hull);
  // A curve that crosses itself (where the shape makes the skin fold through
  // itself) can make Melkman's hull miss points: then the hull of all the
  // points by sorting. Only the points a curve's hull passed over can lie
  // outside the hull of the hulls.
  if (!IsConvexHullOf(*hull, passed_over.data(), passed_over.size())) {
    ConvexHullInto(&flat, hull);
  } else if (curves == 1) {
    StartAtLowerLeft(hull);  // the perimeter then sums as the monotone chain's, to the last bit
  }
}

std::array<BodyMeasurer::Plane, BodyMeasurer::kPlanes> BodyMeasurer::Planes(const std::vector<Eigen::Vector3d>& v,
                                                                          const std::vector<Eigen::Vector3d>& joints) const {
  auto at = [&](int slot) { return v[landmarks_[slot]]; };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto horizontal = [&](double z) { return Plane{Eigen::Vector3d(0, 0, z), up}; };
  std::array<Plane, kNumPlanes> p;
  p[kHeadPlane] = horizontal(at(kEye).z() + 0.02);
  {
    const Eigen::Vector3d axis = (joints[joints_[kHeadTopJoint]] - joints[joints_[kNeckJoint]]).normalized();
    const double z = at(kNeckBaseFront).z() + 0.35 * (at(kNose).z() - at(kNeckBaseFront).z());
    const Eigen::Vector3d n = joints[joints_[kNeckJoint]];
    p[kNeckPlane] = {n + (z - n.z()) / axis.z() * axis, axis};
  }
  {
    const Eigen::Vector3d c = at(kNeckBaseBack), s = at(kNeckBaseFront);
    p[kNeckBasePlane] = {0.5 * (c + s), (s - c).cross(Eigen::Vector3d::UnitY()).normalized()};
    if (p[kNeckBasePlane].normal.z() < 0) p[kNeckBasePlane].normal = -p[kNeckBasePlane].normal;
  }
  p[kShoulderPlane] = horizontal(at(kAcromion).z() - 0.05);
  p[kChestPlane] = horizontal(at(kBust).z());
  p[kWaistPlane] = horizontal(at(kOmphalion).z());
  p[kButtockPlane] = horizontal(at(kButtock).z());
  p[kThighPlane] = horizontal(at(kCrotch).z() - 0.02);
  p[kLowerThighPlane] = horizontal(at(kPatella).z() + 0.08);
  const double z0 = at(kMalleolus).z(), z1 = at(kPatella).z();
  p[kCalfPlane] = horizontal(z0 + calf_level_ * (z1 - z0));
  p[kAnklePlane] = horizontal(z0 + ankle_level_ * (z1 - z0));
  p[kWristPlane] = {at(kStylion), (joints[joints_[kWristJoint]] - joints[joints_[kElbowJoint]]).normalized()};
  {
    const Eigen::Vector3d mid_shoulder = 0.5 * (at(kNeckSide) + at(kAcromion));
    const Eigen::Vector3d normal = Eigen::Vector3d::UnitX().cross(mid_shoulder - at(kCrotch)).normalized();
    p[kVerticalTrunkPlane] = {at(kCrotch), normal, at(kCrotch).z()};  // the tape passes through the crotch, not round a thigh
  }
  p[kHipPlane] = horizontal(at(kTrochanterion).z());
  return p;
}

double BodyMeasurer::PathLength(const std::vector<int>& chain, const std::vector<Eigen::Vector3d>& v,
                                std::vector<Eigen::Vector3d>* points) const {
  // Every 4th vertex of the edge chain: chords of a smooth skin curve, which
  // cut the edge path's zig-zag (about 1 cm edges) and stay on the skin.
  double length = 0;
  size_t last = 0;
  if (points) points->push_back(v[chain[0]]);
  for (size_t i = 4; i < chain.size() + 3; i += 4) {
    const size_t k = std::min(i, chain.size() - 1);
    length += (v[chain[k]] - v[chain[last]]).norm();
    if (points) points->push_back(v[chain[k]]);
    last = k;
    if (k == chain.size() - 1) break;
  }
  return length;
}

MeasurementVector BodyMeasurer::Measure(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints) const {
  return Measure(v, joints, nullptr);
}

MeasurementVector BodyMeasurer::Measure(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
                                        std::array<MeasurementGeometry, kNumMeasurements>* geometry) const {
  return MeasureWith(v, joints, geometry, false, nullptr);
}

bool BodyMeasurer::MeasureFromRequired(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
                                       MeasurementVector* m) const {
  bool complete = true;
  const MeasurementVector values = MeasureWith(v, joints, nullptr, true, &complete);
  if (complete) *m = values;
  return complete;
}

MeasurementVector BodyMeasurer::MeasureWith(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
                                            std::array<MeasurementGeometry, kNumMeasurements>* geometry, bool required_only,
                                            bool* complete) const {
  D3P_REQUIRE(v.size() == model_.mesh.rest_vertices.size()) << v.size() << " vertices for a model of " << model_.mesh.rest_vertices.size();
  MeasurementVector m{};
  auto at = [&](int slot) { return v[landmarks_[slot]]; };
  double floor = 1e300;
  for (int i : sole_) floor = std::min(floor, v[i].z());
  auto record = [&](int index, MeasurementGeometry::Kind kind, std::initializer_list<Eigen::Vector3d> points) {
    if (geometry) (*geometry)[index] = {kind, std::vector<Eigen::Vector3d>(points)};
  };
  auto height = [&](int i, const Eigen::Vector3d& p) {
    m[i] = p.z() - floor;
    record(i, MeasurementGeometry::kCaliper, {p, Eigen::Vector3d(p.x(), p.y(), floor)});
  };
  height(Index("stature"), at(kHeadVertex));
  height(Index("acromialheight"), at(kAcromion));
  height(Index("axillaheight"), at(kAxilla));
  height(Index("cervicaleheight"), at(kCervicale));
  height(Index("chestheight"), at(kBust));
  height(Index("crotchheight"), at(kCrotch));
  height(Index("iliocristaleheight"), at(kIliocristale));
  height(Index("kneeheightmidpatella"), at(kPatella));
  height(Index("lateralmalleolusheight"), at(kMalleolus));
  height(Index("suprasternaleheight"), at(kSuprasternale));
  height(Index("tenthribheight"), at(kTenthRib));
  height(Index("trochanterionheight"), at(kTrochanterion));
  height(Index("waistheightomphalion"), at(kOmphalion));
  {
    // ANSUR measures the wrist with the arm hanging: acromion, radiale and
    // stylion then stand in a vertical line below the acromion.
    const double arm = (at(kRadiale) - at(kAcromion)).norm() + (at(kStylion) - at(kRadiale)).norm();
    height(Index("wristheight"), at(kAcromion) - Eigen::Vector3d(0, 0, arm));
  }

  // Sections: the convex hull in the plane, its perimeter and its world x/y
  // extents (with the points that reach them, for the calipers' picture).
  // The buffers are the calling thread's, so measuring allocates nothing.
  const std::array<Plane, kNumPlanes> planes = Planes(v, joints);
  struct SectionResult {
    double perimeter = 0;
    Eigen::Vector3d min_x, max_x, min_y, max_y;
  };
  std::array<SectionResult, kNumPlanes> sections;
  thread_local Section section, neck_section;
  thread_local std::vector<Eigen::Vector2d> hull;
  for (int p = 0; p < kNumPlanes; ++p) {
    const Plane& plane = planes[p];
    // Most shapes' sections lie within the inner band; it is exact when its rim stays put, as the band's is.
    const bool inner = !inner_bands_[p].cells.empty() && CutBand(inner_bands_[p], v, plane, &section);
    if (!inner && !CutBand(bands_[p], v, plane, &section)) {
      // The section may reach past the band: all the cells of its charts.
      if (required_only) {
        *complete = false;
        return {};
      }
      CutBand(WholeChartBand(p), v, plane, &section);
    }
    SectionResult& r = sections[p];
    if (section.points.empty()) continue;
    const Eigen::Vector3d e1 = plane.normal.unitOrthogonal(), e2 = plane.normal.cross(e1);
    // The neck's tape goes round the neck only: where the plane also cuts the
    // shoulders (shapes far from the population), the curves round its point.
    const bool neck = p == kNeckPlane || p == kNeckBasePlane;
    const Section& kept = neck && CurvesAroundThePoint(section, plane, e1, e2, &neck_section) ? neck_section : section;
    const std::vector<Eigen::Vector3d>& points = kept.points;
    if (IsCaliperPlane(p)) {
      r.min_x = r.max_x = r.min_y = r.max_y = points[0];
      for (const Eigen::Vector3d& q : points) {
        if (q.x() < r.min_x.x()) r.min_x = q;
        if (q.x() > r.max_x.x()) r.max_x = q;
        if (q.y() < r.min_y.y()) r.min_y = q;
        if (q.y() > r.max_y.y()) r.max_y = q;
      }
    }
    if (kGirthOfPlane[p] < 0) continue;  // calipers only
    SectionHull(kept, plane, e1, e2, &hull);
    r.perimeter = HullPerimeter(hull);
    if (geometry) {
      std::vector<Eigen::Vector3d> loop;
      for (const auto& q : hull) loop.push_back(plane.point + q.x() * e1 + q.y() * e2);
      (*geometry)[kGirthOfPlane[p]] = {MeasurementGeometry::kLoop, std::move(loop)};
    }
  }
  for (int p = 0; p < kNumPlanes; ++p) {
    if (kGirthOfPlane[p] >= 0) m[kGirthOfPlane[p]] = sections[p].perimeter;
  }

  auto straight = [&](int i, std::initializer_list<Eigen::Vector3d> points) {
    double length = 0;
    for (auto q = points.begin() + 1; q < points.end(); ++q) length += (*q - *(q - 1)).norm();
    m[i] = length;
    record(i, points.size() == 2 ? MeasurementGeometry::kCaliper : MeasurementGeometry::kPath, points);
  };
  auto skin = [&](int i, std::initializer_list<int> chains, std::initializer_list<Eigen::Vector3d> tail = {}) {
    std::vector<Eigen::Vector3d>* drawn = geometry ? &(*geometry)[i].points : nullptr;
    if (geometry) (*geometry)[i] = {MeasurementGeometry::kPath, {}};
    double length = 0;
    for (int c : chains) length += PathLength(chains_[c], v, drawn);
    Eigen::Vector3d last = v[chains_[*(chains.end() - 1)].back()];
    for (const auto& q : tail) {
      length += (q - last).norm();
      last = q;
      if (drawn) drawn->push_back(q);
    }
    m[i] = length;
  };
  straight(Index("acromionradialelength"), {at(kAcromion), at(kRadiale)});
  straight(Index("radialestylionlength"), {at(kRadiale), at(kStylion)});
  {
    // ANSUR flexes the elbow with the upper arm hanging: the olecranon then
    // points down the humerus, its tip as far beyond the elbow joint as it
    // lies behind the joint at rest. For shoulder–elbow length the forearm
    // points forward (90°); for the spine–wrist sleeve the elbow is flexed
    // fully, the fist at the chin (ANSUR's illustration, dimension 96), and
    // the tape runs from the tip to the stylion.
    const Eigen::Vector3d elbow = joints[joints_[kElbowJoint]];
    const Eigen::Vector3d axis = (elbow - joints[joints_[kShoulderJoint]]).normalized();
    const Eigen::Vector3d joint = at(kAcromion) + axis.dot(elbow - at(kAcromion)) * axis;  // the elbow on the humerus line
    const Eigen::Vector3d tip = joint + (at(kOlecranon) - elbow).norm() * axis;
    const Eigen::Vector3d forearm = (joints[joints_[kWristJoint]] - elbow).normalized();
    const Eigen::Vector3d forward = (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(axis) * axis).normalized();
    const Eigen::Vector3d folded = std::cos(kSleeveElbowFlexion) * axis + std::sin(kSleeveElbowFlexion) * forward;
    straight(Index("shoulderelbowlength"), {at(kAcromion), tip});
    skin(Index("sleevelengthspinewrist"), {kCervicaleToAcromion}, {tip, joint + forearm.dot(at(kStylion) - elbow) * folded});
  }
  skin(Index("shoulderlength"), {kNeckToAcromion});
  straight(Index("sleeveoutseam"), {at(kAcromion), at(kRadiale), at(kStylion)});
  // The midline tapes pulled taut in the sagittal plane, bridging the
  // skin's hollows (the lumbar curve, the fold under the buttocks); the
  // trunk's inside is between the navel and the back waist.
  const Eigen::Vector3d inside = 0.5 * (at(kOmphalion) + at(kBackWaist));
  auto taut = [&](int i, std::initializer_list<int> chains) {
    thread_local std::vector<Eigen::Vector3d> path;
    thread_local std::vector<Eigen::Vector2d> sagittal;
    thread_local std::vector<size_t> touched;
    path.clear();
    sagittal.clear();
    for (int c : chains) {
      for (size_t k = path.empty() ? 0 : 1; k < chains_[c].size(); ++k) {
        path.push_back(v[chains_[c][k]]);
        sagittal.emplace_back(path.back().x(), path.back().z());
      }
    }
    TautPath(sagittal, {inside.x(), inside.z()}, &touched);
    double length = 0;
    for (size_t k = 1; k < touched.size(); ++k) length += (path[touched[k]] - path[touched[k - 1]]).norm();
    m[i] = length;
    if (geometry) {
      (*geometry)[i] = {MeasurementGeometry::kPath, {}};
      for (size_t k : touched) (*geometry)[i].points.push_back(path[k]);
    }
  };
  taut(Index("waistbacklength"), {kCervicaleToBackWaist});
  taut(Index("crotchlengthomphalion"), {kOmphalionToCrotch, kCrotchToBackWaist});
  taut(Index("crotchlengthposterioromphalion"), {kCrotchToBackWaist});

  straight(Index("biacromialbreadth"), {at(kAcromion), at(kRightAcromion)});
  // Caliper extents, drawn between the two points that reach them (at their mean depth or breadth and height).
  auto extent = [&](int i, int plane, bool along_y) {
    const SectionResult& r = sections[plane];
    const Eigen::Vector3d& a = along_y ? r.min_y : r.min_x;
    const Eigen::Vector3d& b = along_y ? r.max_y : r.max_x;
    m[i] = along_y ? b.y() - a.y() : b.x() - a.x();
    Eigen::Vector3d c = 0.5 * (a + b), half = Eigen::Vector3d::Zero();
    half[along_y ? 1 : 0] = 0.5 * m[i];
    record(i, MeasurementGeometry::kCaliper, {c - half, c + half});
  };
  extent(Index("bideltoidbreadth"), kShoulderPlane, true);
  extent(Index("chestbreadth"), kChestPlane, true);
  extent(Index("chestdepth"), kChestPlane, false);
  extent(Index("hipbreadth"), kHipPlane, true);
  extent(Index("waistbreadth"), kWaistPlane, true);
  extent(Index("waistdepth"), kWaistPlane, false);
  extent(Index("buttockdepth"), kButtockPlane, false);
  for (double& x : m) x *= 1000;  // metres → millimetres
  return m;
}

MeasurementVector MeasureShape(const BodyMeasurer& measurer, BodyEvaluator* evaluator, const BodyParameters& shape,
                               std::array<MeasurementGeometry, kNumMeasurements>* geometry) {
  BodyParameters rest = shape;
  rest.pose.setZero();
  evaluator->Evaluate(rest);
  std::vector<Eigen::Vector3d> joints(Skeleton::Default().num_joints());
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) joints[j] = evaluator->Joint(j);
  return measurer.Measure(evaluator->vertices(), joints, geometry);
}

}  // namespace d3p
