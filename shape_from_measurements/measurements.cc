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
#include "body/section_geometry.h"
#include "body/skeleton.h"
#include "core/ansur.h"
#include "core/error.h"
#include "shape_from_measurements/measurement_landmarks.h"
#include "shape_from_measurements/measuring_band.h"

namespace d3p {
namespace {

// Measuring planes.
enum PlaneId {
  kHeadPlane,
  kNeckPlane,
  kNeckBasePlane,
  kShoulderPlane,
  kChestPlane,
  kWaistPlane,
  kButtockPlane,
  kThighPlane,
  kLowerThighPlane,
  kCalfPlane,
  kAnklePlane,
  kWristPlane,
  kVerticalTrunkPlane,
  kHipPlane,
  kNumPlanes
};
static_assert(BodyMeasurer::kPlanes == kNumPlanes);

// The girth each plane measures (−1: the plane serves only calipers).
constexpr int kGirthOfPlane[kNumPlanes] = {MeasurementIndex("headcircumference"),
                                           MeasurementIndex("neckcircumference"),
                                           MeasurementIndex("neckcircumferencebase"),
                                           MeasurementIndex("shouldercircumference"),
                                           MeasurementIndex("chestcircumference"),
                                           MeasurementIndex("waistcircumference"),
                                           MeasurementIndex("buttockcircumference"),
                                           MeasurementIndex("thighcircumference"),
                                           MeasurementIndex("lowerthighcircumference"),
                                           MeasurementIndex("calfcircumference"),
                                           MeasurementIndex("anklecircumference"),
                                           MeasurementIndex("wristcircumference"),
                                           MeasurementIndex("verticaltrunkcircumferenceusa"),
                                           -1};
// The planes whose sections' extents give breadths and depths.
constexpr bool IsCaliperPlane(int p) {
  return p == kShoulderPlane || p == kChestPlane || p == kWaistPlane || p == kButtockPlane ||
         p == kHipPlane;
}
enum Chain {
  kNeckToAcromion,
  kCervicaleToAcromion,
  kCervicaleToBackWaist,
  kOmphalionToCrotch,
  kCrotchToBackWaist,
  kNumChains
};

// Charts each plane's section may use.
bool PlaneChart(int plane, int c) {
  switch (plane) {
    case kHeadPlane:
      return IsHeadChart(c);
    case kNeckPlane:
    case kNeckBasePlane:
      return IsTorsoChart(c) || IsHeadChart(c);
    case kShoulderPlane:
      return IsTorsoChart(c) || IsUpperArmChart(c);
    case kChestPlane:
    case kWaistPlane:
      return IsTorsoChart(c);
    case kVerticalTrunkPlane:
      return IsTorsoChart(c) || IsUpperLegChart(c);  // the torso charts end above the crotch
    case kButtockPlane:
    case kHipPlane:
      return !IsArmOrHandChart(c);
    case kThighPlane:
      return IsLeftUpperLeg(c);
    case kLowerThighPlane:
      return IsLeftUpperLeg(c) || IsLeftLowerLeg(c);
    case kCalfPlane:
      return IsLeftLowerLeg(c);
    case kAnklePlane:
      return IsLeftLowerLeg(c) || c == kChartLeftFoot;
    case kWristPlane:
      return IsLeftLowerArm(c) || c == kChartLeftHand;
    default:
      return false;
  }
}

// The elbow's flexion for the spine–wrist sleeve: fully flexed, the
// skeleton's limit (AAOS's normal maximum), as ANSUR's fist at the chin.
const double kSleeveElbowFlexion = 150 * M_PI / 180;

// Half-width of each plane's band of rest triangles (metres): wide enough for
// the plane to move with any shape inside the model's range, and for the
// skin to slide through it (the waist's: the flanks' slab, 2 cm per unit).
constexpr double kBand[kNumPlanes] = {0.012, 0.015, 0.045, 0.08, 0.035, 0.045, 0.015,
                                      0.045, 0.025, 0.02,  0.02, 0.015, 0.075, 0.015};
// The widest bands (4 cm and more: neck base, shoulder, waist, thigh, vertical
// trunk) have a 2 cm band inside them, cut first and kept when its own rim
// stays put, as it does for most shapes of the prior with a fraction of the
// corners (docs/measurements.md, "Rules"). The chest's band has none: it is
// 3.5 cm wide for a fold 3 cm above its plane at rest, which lies wholly
// outside a narrower band and touches none of its rim corners.
constexpr double kInnerBand = 0.02;

// Shortest edge path between two vertices over the rest mesh (Dijkstra).
std::vector<int> ShortestEdgePath(const std::vector<Eigen::Vector3d>& v,
                                  const std::vector<std::vector<int>>& neighbours, int from,
                                  int to) {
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
  D3P_REQUIRE(previous[to] >= 0 || from == to)
      << "no skin path between vertices " << from << " and " << to;
  std::vector<int> path;
  for (int i = to; i >= 0; i = previous[i]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace

// The measurer's precomputed topology: landmark vertices, the cells near
// each measuring plane, skin paths as vertex chains. Immutable once built,
// but for the whole-chart bands, made at first use (thread-safe).
struct BodyMeasurer::Impl {
  using Band = MeasuringBand;
  using Plane = MeasuringPlane;
  using Section = BandSection;

  Impl(const BodyModel& model, double band_scale);

  // The band of `cells` (indices into cells_).
  Band MakeBand(const std::vector<int>& cells, const Eigen::Vector3d& across) const {
    return MakeMeasuringBand(cells_, rest_vertices_, cells, across);
  }
  // The cells of plane `p`'s charts (and near its point, for the neck and wrist planes).
  std::vector<int> ChartCells(int p) const;
  // Plane p's section from all the cells of its charts, built at first use.
  const Band& WholeChartBand(int p) const;
  MeasurementVector MeasureWith(const std::vector<Eigen::Vector3d>& v,
                                const std::vector<Eigen::Vector3d>& joints,
                                std::array<MeasurementGeometry, kNumMeasurements>* geometry,
                                bool required_only, bool* complete) const;
  // The planes of the girth-like measurements, from landmarks and joints.
  std::array<Plane, kPlanes> Planes(const std::vector<Eigen::Vector3d>& v,
                                    const std::vector<Eigen::Vector3d>& joints) const;
  double PathLength(const std::vector<int>& chain, const std::vector<Eigen::Vector3d>& v,
                    std::vector<Eigen::Vector3d>* points) const;

  // A copy: the whole-chart bands are built from it later, whatever became of the model.
  const std::vector<Eigen::Vector3d> rest_vertices_;
  std::vector<std::array<int, 4>> cells_;  // the mesh's quads and other triangles (corner 0
                                           // repeated), in the order of their first triangle
  std::vector<int> cell_chart_;
  std::vector<Band> bands_;        // by plane index
  std::vector<Band> inner_bands_;  // narrower, tried first (none where the band is narrow already)
  std::array<Plane, kPlanes> rest_planes_;
  struct WholeChartBands;
  std::shared_ptr<WholeChartBands> whole_;
  std::vector<int> sole_;                        // vertices that can be the lowest
  std::vector<int> landmarks_;                   // by the Landmark enum
  std::vector<std::vector<int>> chains_;         // skin paths, by the Chain enum
  std::vector<int> joints_;                      // skeleton joint ids used
  double calf_level_ = 0.5, ankle_level_ = 0.2;  // between malleolus and knee, found at rest
  std::vector<int> required_;
  // The reading's offsets (the model's measurement_offsets_mm and slopes).
  void AddOffsets(const ShapeOffsetVector& beta, MeasurementVector* m) const;
  MeasurementVector offsets_mm_;  // the model's measurement_offsets_mm, by index
  struct OffsetSlope {
    int measurement, beta;
    double mm;  // per unit of β
  };
  std::vector<OffsetSlope> offset_slopes_;
};

BodyMeasurer::BodyMeasurer(const BodyModel& model, double band_scale)
    : impl_(std::make_shared<const Impl>(model, band_scale)) {}

const std::vector<int>& BodyMeasurer::required_vertices() const { return impl_->required_; }

BodyMeasurer::Impl::Impl(const BodyModel& model, double band_scale)
    : rest_vertices_(model.mesh.rest_vertices) {
  D3P_REQUIRE(band_scale > 0) << "band scale " << band_scale;
  offsets_mm_.fill(0);
  auto index_of = [&](const std::string& name, const std::string& field) {
    const int i = FindMeasurement(name);
    if (i < 0)
      ThrowInputError("body model '" + model.name + "'", field,
                      "not one of the 44 measurements (docs/measurements.md)", name);
    return i;
  };
  for (const auto& [name, mm] : model.measurement_offsets_mm)
    offsets_mm_[index_of(name, "measurement_offsets_mm." + name)] = mm;
  for (const auto& [name, slopes] : model.measurement_offset_slopes_mm) {
    const int i = index_of(name, "measurement_offset_slopes_mm." + name);
    for (const auto& [beta_name, mm] : slopes)
      offset_slopes_.push_back({i, model.BetaIndex(beta_name), mm});
  }
  const std::vector<Eigen::Vector3d>& v = model.mesh.rest_vertices;
  const Triangles& triangles = model.triangles;
  // The cells the sections cut: each quad fan of one chart as its quad
  // (a tape passes by the centre vertices, which only subdivide the quads),
  // every other triangle as itself.
  {
    const QuadFans fans =
        FindQuadFans(static_cast<int>(v.size()), triangles, model.triangle_charts);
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
  std::vector<Eigen::Vector3d> rest_joints(model.rest.joint_positions.begin(),
                                           model.rest.joint_positions.end());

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
  double floor_z = 0;
  landmarks_ = FindMeasurementLandmarks(model, vertex_charts, rest_joints, joints_, &floor_z);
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
    landmarks_[kNeckSide] = landmarks_[kNeckBaseFront];  // provisional: Planes() reads it only for
                                                         // the vertical trunk plane
    rest_planes_ = Planes(v, rest_joints);
    const Plane& base = rest_planes_[kNeckBasePlane];  // the same plane with the final neck side
    Section section, around;
    CutBand(WholeChartBand(kNeckBasePlane), v, base, &section);
    const Eigen::Vector3d e1 = base.normal.unitOrthogonal(), e2 = base.normal.cross(e1);
    D3P_REQUIRE(CurvesAroundThePoint(section, base, e1, e2, &around))
        << "the neck-base plane's section has no curve round the neck";
    const Eigen::Vector3d side = *std::max_element(
        around.points.begin(), around.points.end(),
        [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.y() < b.y(); });
    landmarks_[kNeckSide] = BestVertex(
        static_cast<int>(v.size()), [&](int i) { return -(v[i] - side).norm(); },
        [&](int i) {
          return std::abs(base.normal.dot(v[i] - base.point)) < 0.005 &&
                 (HasChart(vertex_charts[i], IsTorsoChart) ||
                  HasChart(vertex_charts[i], IsHeadChart));
        },
        "neck side");
    rest_planes_ = Planes(v, rest_joints);
  }
  // Bands of cells near each measuring plane at rest and, for a model with a
  // sex direction, at each sex's value (where the fit holds every sheet
  // that gives the sex).
  struct Reference {
    std::vector<Eigen::Vector3d> v;
    std::array<Plane, kNumPlanes> planes;
  };
  std::vector<Reference> references = {{v, rest_planes_}};
  if (const int sex = model.SexDirection(); sex >= 0) {
    BodyEvaluator evaluator(model);
    std::vector<Eigen::Vector3d> joints(model.rest.joint_positions.size());
    for (double value : {model.beta[sex].female, model.beta[sex].male}) {
      BodyParameters shape;
      shape.beta[sex] = value;
      evaluator.Evaluate(shape);
      for (size_t j = 0; j < joints.size(); ++j) joints[j] = evaluator.Joint(static_cast<int>(j));
      references.push_back({evaluator.vertices(), Planes(evaluator.vertices(), joints)});
    }
  }
  const double crotch_z = v[landmarks_[kCrotch]].z(),
               shoulder_rise = v[landmarks_[kAcromion]].z() - crotch_z;
  auto band_of = [&](int p, double width) {
    std::vector<int> band_cells, left_out;
    for (int cell : ChartCells(p)) {
      bool near = false;
      for (int k = 0; k < 4; ++k) {
        // The vertical trunk plane turns about the crotch as the shoulders
        // move, so it moves least near the crotch: its band is half as wide
        // there and widens to its full width halfway up to the acromion
        // (1,291 corners against 1,707 at full width throughout).
        const int i = cells_[cell][k];
        const double taper = p == kVerticalTrunkPlane
                                 ? std::clamp(0.5 + (v[i].z() - crotch_z) / shoulder_rise, 0.5, 1.0)
                                 : 1.0;
        for (const Reference& r : references)
          near |= std::abs(r.planes[p].normal.dot(r.v[i] - r.planes[p].point)) <
                  band_scale * width * taper;
      }
      (near ? band_cells : left_out).push_back(cell);
    }
    D3P_REQUIRE(!band_cells.empty()) << "measuring plane " << p << " cuts no cell of the rest mesh";
    Band band = MakeBand(band_cells, rest_planes_[p].normal);
    std::unordered_map<int, int> corner;
    for (size_t k = 0; k < band.vertices.size(); ++k)
      corner.emplace(band.vertices[k], static_cast<int>(k));
    std::set<int> rim;
    for (int cell : left_out) {
      for (int i : cells_[cell]) {
        if (auto it = corner.find(i); it != corner.end()) rim.insert(it->second);
      }
    }
    for (int k : rim)
      band.rim_side[k] =
          1 | (rest_planes_[p].normal.dot(v[band.vertices[k]] - rest_planes_[p].point) < 0) << 1;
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
  chains_[kNeckToAcromion] =
      ShortestEdgePath(v, neighbours, landmarks_[kNeckSide], landmarks_[kAcromion]);
  chains_[kCervicaleToAcromion] =
      ShortestEdgePath(v, neighbours, landmarks_[kCervicale], landmarks_[kAcromion]);
  chains_[kCervicaleToBackWaist] =
      ShortestEdgePath(v, neighbours, landmarks_[kCervicale], landmarks_[kBackWaist]);
  chains_[kOmphalionToCrotch] =
      ShortestEdgePath(v, neighbours, landmarks_[kOmphalion], landmarks_[kCrotch]);
  chains_[kCrotchToBackWaist] =
      ShortestEdgePath(v, neighbours, landmarks_[kCrotch], landmarks_[kBackWaist]);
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

struct BodyMeasurer::Impl::WholeChartBands {
  std::array<std::once_flag, kNumPlanes> once;
  std::array<Band, kNumPlanes> bands;
};

std::vector<int> BodyMeasurer::Impl::ChartCells(int p) const {
  const std::vector<Eigen::Vector3d>& v = rest_vertices_;
  std::vector<int> out;
  for (size_t c = 0; c < cells_.size(); ++c) {
    if (!PlaneChart(p, cell_chart_[c])) continue;
    // Planes of the head and neck also stay close to their point (the head
    // charts reach the shoulders' height nowhere, but the trunk does).
    if ((p == kNeckPlane || p == kNeckBasePlane || p == kWristPlane) &&
        (v[cells_[c][0]] - rest_planes_[p].point).norm() >= 0.15)
      continue;
    out.push_back(static_cast<int>(c));
  }
  return out;
}

const MeasuringBand& BodyMeasurer::Impl::WholeChartBand(int p) const {
  std::call_once(whole_->once[p],
                 [&] { whole_->bands[p] = MakeBand(ChartCells(p), rest_planes_[p].normal); });
  return whole_->bands[p];
}

std::array<MeasuringPlane, BodyMeasurer::kPlanes> BodyMeasurer::Impl::Planes(
    const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints) const {
  auto at = [&](int slot) { return v[landmarks_[slot]]; };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto horizontal = [&](double z) { return Plane{Eigen::Vector3d(0, 0, z), up}; };
  std::array<Plane, kNumPlanes> p;
  p[kHeadPlane] = horizontal(at(kEye).z() + 0.02);
  {
    const Eigen::Vector3d axis =
        (joints[joints_[kHeadTopJoint]] - joints[joints_[kNeckJoint]]).normalized();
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
  p[kWristPlane] = {at(kStylion),
                    (joints[joints_[kWristJoint]] - joints[joints_[kElbowJoint]]).normalized()};
  {
    const Eigen::Vector3d mid_shoulder = 0.5 * (at(kNeckSide) + at(kAcromion));
    const Eigen::Vector3d normal =
        Eigen::Vector3d::UnitX().cross(mid_shoulder - at(kCrotch)).normalized();
    p[kVerticalTrunkPlane] = {
        at(kCrotch), normal,
        at(kCrotch).z()};  // the tape passes through the crotch, not round a thigh
  }
  p[kHipPlane] = horizontal(at(kTrochanterion).z());
  return p;
}

double BodyMeasurer::Impl::PathLength(const std::vector<int>& chain,
                                      const std::vector<Eigen::Vector3d>& v,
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

MeasurementVector BodyMeasurer::Measure(const std::vector<Eigen::Vector3d>& v,
                                        const std::vector<Eigen::Vector3d>& joints,
                                        const ShapeOffsetVector& beta) const {
  return Measure(v, joints, beta, nullptr);
}

MeasurementVector BodyMeasurer::Measure(
    const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
    const ShapeOffsetVector& beta,
    std::array<MeasurementGeometry, kNumMeasurements>* geometry) const {
  MeasurementVector m = impl_->MeasureWith(v, joints, geometry, false, nullptr);
  impl_->AddOffsets(beta, &m);
  return m;
}

bool BodyMeasurer::MeasureFromRequired(const std::vector<Eigen::Vector3d>& v,
                                       const std::vector<Eigen::Vector3d>& joints,
                                       const ShapeOffsetVector& beta, MeasurementVector* m) const {
  bool complete = true;
  MeasurementVector values = impl_->MeasureWith(v, joints, nullptr, true, &complete);
  if (!complete) return false;
  impl_->AddOffsets(beta, &values);
  *m = values;
  return true;
}

MeasurementVector BodyMeasurer::Impl::MeasureWith(
    const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
    std::array<MeasurementGeometry, kNumMeasurements>* geometry, bool required_only,
    bool* complete) const {
  D3P_REQUIRE(v.size() == rest_vertices_.size())
      << v.size() << " vertices for a model of " << rest_vertices_.size();
  MeasurementVector m{};
  auto at = [&](int slot) { return v[landmarks_[slot]]; };
  double floor = 1e300;
  for (int i : sole_) floor = std::min(floor, v[i].z());
  auto record = [&](int index, MeasurementGeometry::Kind kind,
                    std::initializer_list<Eigen::Vector3d> points) {
    if (geometry) (*geometry)[index] = {kind, std::vector<Eigen::Vector3d>(points)};
  };
  auto height = [&](int i, const Eigen::Vector3d& p) {
    m[i] = p.z() - floor;
    record(i, MeasurementGeometry::kCaliper, {p, Eigen::Vector3d(p.x(), p.y(), floor)});
  };
  height(MeasurementIndex("stature"), at(kHeadVertex));
  height(MeasurementIndex("acromialheight"), at(kAcromion));
  height(MeasurementIndex("axillaheight"), at(kAxilla));
  height(MeasurementIndex("cervicaleheight"), at(kCervicale));
  height(MeasurementIndex("chestheight"), at(kBust));
  height(MeasurementIndex("crotchheight"), at(kCrotch));
  height(MeasurementIndex("iliocristaleheight"), at(kIliocristale));
  height(MeasurementIndex("kneeheightmidpatella"), at(kPatella));
  height(MeasurementIndex("lateralmalleolusheight"), at(kMalleolus));
  height(MeasurementIndex("suprasternaleheight"), at(kSuprasternale));
  height(MeasurementIndex("tenthribheight"), at(kTenthRib));
  height(MeasurementIndex("trochanterionheight"), at(kTrochanterion));
  height(MeasurementIndex("waistheightomphalion"), at(kOmphalion));
  {
    // ANSUR measures the wrist with the arm hanging: acromion, radiale and
    // stylion then stand in a vertical line below the acromion.
    const double arm = (at(kRadiale) - at(kAcromion)).norm() + (at(kStylion) - at(kRadiale)).norm();
    height(MeasurementIndex("wristheight"), at(kAcromion) - Eigen::Vector3d(0, 0, arm));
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
    // Most shapes' sections lie within the inner band; it is exact when its rim stays put, as the
    // band's is.
    const bool inner =
        !inner_bands_[p].cells.empty() && CutBand(inner_bands_[p], v, plane, &section);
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
    const Section& kept = neck && CurvesAroundThePoint(section, plane, e1, e2, &neck_section)
                              ? neck_section
                              : section;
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
    record(i, points.size() == 2 ? MeasurementGeometry::kCaliper : MeasurementGeometry::kPath,
           points);
  };
  auto skin = [&](int i, std::initializer_list<int> chains,
                  std::initializer_list<Eigen::Vector3d> tail = {}) {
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
  straight(MeasurementIndex("acromionradialelength"), {at(kAcromion), at(kRadiale)});
  straight(MeasurementIndex("radialestylionlength"), {at(kRadiale), at(kStylion)});
  {
    // ANSUR flexes the elbow with the upper arm hanging: the olecranon then
    // points down the humerus, its tip as far beyond the elbow joint as it
    // lies behind the joint at rest. For shoulder–elbow length the forearm
    // points forward (90°); for the spine–wrist sleeve the elbow is flexed
    // fully, the fist at the chin (ANSUR's illustration, dimension 96), and
    // the tape runs from the tip to the stylion.
    const Eigen::Vector3d elbow = joints[joints_[kElbowJoint]];
    const Eigen::Vector3d axis = (elbow - joints[joints_[kShoulderJoint]]).normalized();
    const Eigen::Vector3d joint =
        at(kAcromion) + axis.dot(elbow - at(kAcromion)) * axis;  // the elbow on the humerus line
    const Eigen::Vector3d tip = joint + (at(kOlecranon) - elbow).norm() * axis;
    const Eigen::Vector3d forearm = (joints[joints_[kWristJoint]] - elbow).normalized();
    const Eigen::Vector3d forward =
        (Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(axis) * axis).normalized();
    const Eigen::Vector3d folded =
        std::cos(kSleeveElbowFlexion) * axis + std::sin(kSleeveElbowFlexion) * forward;
    straight(MeasurementIndex("shoulderelbowlength"), {at(kAcromion), tip});
    skin(MeasurementIndex("sleevelengthspinewrist"), {kCervicaleToAcromion},
         {tip, joint + forearm.dot(at(kStylion) - elbow) * folded});
  }
  skin(MeasurementIndex("shoulderlength"), {kNeckToAcromion});
  straight(MeasurementIndex("sleeveoutseam"), {at(kAcromion), at(kRadiale), at(kStylion)});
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
    for (size_t k = 1; k < touched.size(); ++k)
      length += (path[touched[k]] - path[touched[k - 1]]).norm();
    m[i] = length;
    if (geometry) {
      (*geometry)[i] = {MeasurementGeometry::kPath, {}};
      for (size_t k : touched) (*geometry)[i].points.push_back(path[k]);
    }
  };
  taut(MeasurementIndex("waistbacklength"), {kCervicaleToBackWaist});
  taut(MeasurementIndex("crotchlengthomphalion"), {kOmphalionToCrotch, kCrotchToBackWaist});
  taut(MeasurementIndex("crotchlengthposterioromphalion"), {kCrotchToBackWaist});

  straight(MeasurementIndex("biacromialbreadth"), {at(kAcromion), at(kRightAcromion)});
  // Caliper extents, drawn between the two points that reach them (at their mean depth or breadth
  // and height).
  auto extent = [&](int i, int plane, bool along_y) {
    const SectionResult& r = sections[plane];
    const Eigen::Vector3d& a = along_y ? r.min_y : r.min_x;
    const Eigen::Vector3d& b = along_y ? r.max_y : r.max_x;
    m[i] = along_y ? b.y() - a.y() : b.x() - a.x();
    Eigen::Vector3d c = 0.5 * (a + b), half = Eigen::Vector3d::Zero();
    half[along_y ? 1 : 0] = 0.5 * m[i];
    record(i, MeasurementGeometry::kCaliper, {c - half, c + half});
  };
  extent(MeasurementIndex("bideltoidbreadth"), kShoulderPlane, true);
  extent(MeasurementIndex("chestbreadth"), kChestPlane, true);
  extent(MeasurementIndex("chestdepth"), kChestPlane, false);
  extent(MeasurementIndex("hipbreadth"), kHipPlane, true);
  extent(MeasurementIndex("waistbreadth"), kWaistPlane, true);
  extent(MeasurementIndex("waistdepth"), kWaistPlane, false);
  extent(MeasurementIndex("buttockdepth"), kButtockPlane, false);
  for (double& x : m) x *= 1000;  // metres → millimetres
  return m;
}

void BodyMeasurer::Impl::AddOffsets(const ShapeOffsetVector& beta, MeasurementVector* m) const {
  for (int i = 0; i < kNumMeasurements; ++i) (*m)[i] += offsets_mm_[i];
  for (const OffsetSlope& s : offset_slopes_) (*m)[s.measurement] += s.mm * beta[s.beta];
}

MeasurementVector MeasureShape(const BodyMeasurer& measurer, BodyEvaluator* evaluator,
                               const BodyParameters& shape,
                               std::array<MeasurementGeometry, kNumMeasurements>* geometry) {
  BodyParameters rest = shape;
  rest.pose.setZero();
  evaluator->Evaluate(rest);
  std::vector<Eigen::Vector3d> joints(Skeleton::Default().num_joints());
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) joints[j] = evaluator->Joint(j);
  return measurer.Measure(evaluator->vertices(), joints, shape.beta, geometry);
}

}  // namespace d3p
