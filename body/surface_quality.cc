#include "body/surface_quality.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "body/mesh_topology.h"
#include "body/section_geometry.h"
#include "body/skinning.h"
#include "core/error.h"

namespace d3p {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

Eigen::Vector3d Normal(const std::vector<Eigen::Vector3d>& v, const std::array<int, 3>& t) {
  return (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).normalized();
}

void Summarise(std::vector<std::pair<double, Eigen::Vector3d>>* angles, DihedralStats* s) {
  s->edges = static_cast<int>(angles->size());
  if (angles->empty()) return;
  auto by_angle = [](const auto& a, const auto& b) { return a.first < b.first; };
  const auto worst = std::max_element(angles->begin(), angles->end(), by_angle);
  s->max_degrees = worst->first;
  s->worst_edge_midpoint = worst->second;
  for (const auto& a : *angles) s->folded += a.first > kFoldedDihedralDegrees;
  const size_t k = std::min(angles->size() - 1, static_cast<size_t>(0.999 * angles->size()));
  std::nth_element(angles->begin(), angles->begin() + k, angles->end(), by_angle);
  s->p999_degrees = (*angles)[k].first;
}

// The net turn of the polyline's heading in every `window` of arc length; the largest |turn|.
double SharpestTurn(const std::vector<Eigen::Vector2d>& p, bool closed, double window) {
  // Cuts a hair from a vertex give near-zero segments of arbitrary heading.
  std::vector<Eigen::Vector2d> q;
  for (const auto& x : p) {
    if (q.empty() || (x - q.back()).norm() > 1e-5) q.push_back(x);
  }
  if (closed && q.size() > 1 && (q.front() - q.back()).norm() <= 1e-5) q.pop_back();
  if (q.size() < 3) return 0;
  const size_t n = q.size();
  // Turn at each interior vertex, and its arc position.
  std::vector<double> turn, s;
  auto heading_change = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const Eigen::Vector2d& c) {
    const Eigen::Vector2d u = b - a, w = c - b;
    return std::atan2(u.x() * w.y() - u.y() * w.x(), u.dot(w));
  };
  const size_t laps = closed ? 2 : 1;  // a closed outline twice round: windows across its start
  double arc = 0;
  for (size_t lap = 0; lap < laps; ++lap) {
    for (size_t i = 0; i < n; ++i) {
      if (!closed && (i == 0 || i + 1 == n)) {
        if (i + 1 < n) arc += (q[i + 1] - q[i]).norm();
        continue;
      }
      const Eigen::Vector2d& a = q[(i + n - 1) % n];
      const Eigen::Vector2d& b = q[i];
      const Eigen::Vector2d& c = q[(i + 1) % n];
      turn.push_back(heading_change(a, b, c));
      s.push_back(arc);
      arc += (c - b).norm();
    }
  }
  double best = 0, sum = 0;
  size_t end = 0;
  for (size_t start = 0; start < turn.size(); ++start) {
    while (end < turn.size() && s[end] - s[start] <= window) sum += turn[end++];
    best = std::max(best, std::abs(sum));
    sum -= turn[start];
  }
  return best * kDegrees;
}

}  // namespace

ChartGroup ChartGroupOf(int c) {
  if (IsTorsoChart(c)) return ChartGroup::kTorso;
  if (IsHandChart(c)) return ChartGroup::kHands;
  if (IsArmOrHandChart(c)) return ChartGroup::kArms;
  if (IsHeadChart(c)) return ChartGroup::kHead;
  if (c == kChartLeftFoot || c == kChartRightFoot) return ChartGroup::kFeet;
  return ChartGroup::kLegs;
}

std::vector<bool> TorsoAndLimbTriangles(const BodyModel& model) {
  std::vector<bool> marked(model.triangles.size());
  for (size_t t = 0; t < marked.size(); ++t) {
    const ChartGroup g = ChartGroupOf(model.triangle_charts[t]);
    marked[t] = g == ChartGroup::kTorso || g == ChartGroup::kArms || g == ChartGroup::kLegs;
  }
  return marked;
}

const char* ChartGroupName(ChartGroup g) {
  static constexpr const char* kNames[kNumChartGroups] = {"torso", "arms", "legs",
                                                          "hands", "feet", "head"};
  return kNames[static_cast<int>(g)];
}

double SharpestSectionTurn(const std::vector<Eigen::Vector3d>& v,
                           const std::vector<std::array<int, 3>>& triangles,
                           const std::vector<bool>& include, double z, double window) {
  // Each crossed edge's cut point, linked to the other cut of each triangle it borders.
  std::unordered_map<std::uint64_t, int> point_of_edge;
  std::vector<Eigen::Vector2d> points;
  std::vector<std::array<int, 2>> links;
  auto cut = [&](int a, int b) {
    const auto [it, fresh] =
        point_of_edge.try_emplace(EdgeKey(a, b), static_cast<int>(points.size()));
    if (fresh) {
      const Eigen::Vector3d x = EdgeCut(v[a], v[b], v[a].z() - z, v[b].z() - z);
      points.emplace_back(x.x(), x.y());
      links.push_back({-1, -1});
    }
    return it->second;
  };
  auto link = [&](int from, int to) {
    auto& l = links[from];
    (l[0] < 0 ? l[0] : l[1]) = to;
  };
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (!include[t]) continue;
    int ends[2], found = 0;
    for (int k = 0; k < 3 && found < 2; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      if ((v[a].z() < z) != (v[b].z() < z)) ends[found++] = cut(a, b);
    }
    if (found != 2) continue;
    link(ends[0], ends[1]);
    link(ends[1], ends[0]);
  }
  std::vector<bool> used(points.size(), false);
  double best = 0;
  auto follow = [&](int start, bool* closed) {
    std::vector<Eigen::Vector2d> chain;
    int previous = -1, at = start;
    *closed = false;
    while (at >= 0 && !used[at]) {
      used[at] = true;
      chain.push_back(points[at]);
      const auto& l = links[at];
      const int next = l[0] != previous ? l[0] : l[1];
      previous = at;
      at = next;
      if (at == start) *closed = true;
    }
    return chain;
  };
  // Open pieces from their ends first, then the closed loops.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < points.size(); ++i) {
      if (used[i]) continue;
      const bool is_end = links[i][1] < 0;
      if (pass == 0 && !is_end) continue;
      bool closed = false;
      const auto chain = follow(static_cast<int>(i), &closed);
      best = std::max(best, SharpestTurn(chain, closed, window));
    }
  }
  return best;
}

namespace {

// What a body's surface is measured on that its shape does not change: the
// triangles across each edge and the torso's triangles.
struct SurfaceTopology {
  std::vector<std::array<int, 3>> neighbours;
  std::vector<bool> torso;
  explicit SurfaceTopology(const BodyModel& model)
      : neighbours(TriangleNeighbours(model.num_vertices(), model.triangles)),
        torso(model.triangles.size()) {
    for (size_t t = 0; t < torso.size(); ++t) torso[t] = IsTorsoChart(model.triangle_charts[t]);
  }
};

SurfaceQuality MeasureSurface(const BodyModel& model, const SurfaceTopology& topology,
                              const std::vector<Eigen::Vector3d>& v) {
  SurfaceQuality q;
  const auto& triangles = model.triangles;
  const auto& neighbours = topology.neighbours;
  std::vector<Eigen::Vector3d> normals(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) normals[t] = Normal(v, triangles[t]);
  std::array<std::vector<std::pair<double, Eigen::Vector3d>>, kNumChartGroups> angles;
  std::vector<std::pair<double, Eigen::Vector3d>> body;
  auto is_torso_or_limb = [](ChartGroup g) {
    return g == ChartGroup::kTorso || g == ChartGroup::kArms || g == ChartGroup::kLegs;
  };
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int u = neighbours[t][k];
      if (u < static_cast<int>(t)) continue;  // each edge once; boundaries skipped
      const double cosine = std::clamp(normals[t].dot(normals[u]), -1.0, 1.0);
      const double degrees = std::acos(cosine) * kDegrees;
      const Eigen::Vector3d mid = 0.5 * (v[triangles[t][k]] + v[triangles[t][(k + 1) % 3]]);
      const ChartGroup a = ChartGroupOf(model.triangle_charts[t]),
                       b = ChartGroupOf(model.triangle_charts[u]);
      if (a == b) angles[static_cast<int>(a)].emplace_back(degrees, mid);
      if (is_torso_or_limb(a) && is_torso_or_limb(b)) body.emplace_back(degrees, mid);
    }
  }
  for (int g = 0; g < kNumChartGroups; ++g) Summarise(&angles[g], &q.groups[g]);
  Summarise(&body, &q.torso_and_limbs);
  const auto [floor, top] = HeightRange(v);
  for (size_t l = 0; l < kSectionLevels.size(); ++l) {
    q.section_turn_degrees[l] =
        SharpestSectionTurn(v, triangles, topology.torso, floor + kSectionLevels[l] * (top - floor),
                            kSectionTurnWindow);
  }
  return q;
}

}  // namespace

std::pair<double, double> HeightRange(const std::vector<Eigen::Vector3d>& vertices) {
  double floor = 1e300, top = -1e300;
  for (const auto& p : vertices) {
    floor = std::min(floor, p.z());
    top = std::max(top, p.z());
  }
  return {floor, top};
}

SurfaceQuality MeasureSurfaceQuality(const BodyModel& model,
                                     const std::vector<Eigen::Vector3d>& v) {
  return MeasureSurface(model, SurfaceTopology(model), v);
}

std::vector<DirectionSurface> MeasureDirectionSurfaces(const BodyModel& model, double sigmas) {
  SkinningEvaluator evaluator(Skeleton::Default(), model.rest, model.mesh);
  const SurfaceTopology topology(model);
  std::vector<DirectionSurface> out;
  for (int k = 0; k < kNumBoneScales + kNumShapeOffsets; ++k) {
    const bool shape = k >= kNumBoneScales;
    const ShapeParameter& p = shape ? model.beta[k - kNumBoneScales] : model.alpha[k];
    const std::array<double, 2> values = p.HasSexValues()
                                             ? std::array{p.female, p.male}
                                             : std::array{-sigmas * p.sigma, sigmas * p.sigma};
    for (double value : values) {
      BoneScaleVector alpha = BoneScaleVector::Zero();
      ShapeOffsetVector beta = ShapeOffsetVector::Zero();
      (shape ? beta[k - kNumBoneScales] : alpha[k]) = value;
      evaluator.Evaluate(PoseVector::Zero(), alpha, beta);
      out.push_back({p.name, shape, p.sigma > 0 ? value / p.sigma : 0,
                     MeasureSurface(model, topology, evaluator.vertices())});
    }
  }
  return out;
}

bool ShapeDirectionsMeet(const std::vector<DirectionSurface>& surfaces, const SurfaceAims& aims,
                         std::string* why) {
  for (const DirectionSurface& d : surfaces) {
    std::string reason;
    if (!d.quality.Meets(aims, &reason)) {
      if (why) *why = d.name + " at " + FormatDouble(d.sigmas) + " sigma: " + reason;
      return false;
    }
  }
  return true;
}

std::string DirectionSurfaceTable(const std::vector<DirectionSurface>& surfaces) {
  std::ostringstream out;
  out << "direction            sigma   dihedral max  p99.9   section turns (0.64 0.68 0.72 of "
         "stature)\n";
  for (const DirectionSurface& d : surfaces) {
    out << (d.is_shape_direction ? "b " : "a ") << std::left << std::setw(18) << d.name
        << std::right << std::fixed << std::setprecision(2) << std::setw(6) << d.sigmas
        << std::setprecision(1) << std::setw(12) << d.quality.torso_and_limbs.max_degrees
        << std::setw(8) << d.quality.torso_and_limbs.p999_degrees;
    for (double t : d.quality.section_turn_degrees) out << std::setw(7) << t;
    out << (d.quality.FoldedEdges() > 0 ? "  folded" : "") << "\n";
  }
  return out.str();
}

int SurfaceQuality::FoldedEdges() const { return torso_and_limbs.folded; }

bool SurfaceQuality::Meets(const SurfaceAims& aims, std::string* why) const {
  std::ostringstream reason;
  reason << std::fixed << std::setprecision(1);
  if (FoldedEdges() > 0) {
    reason << FoldedEdges() << " folded edge(s) (dihedral above " << kFoldedDihedralDegrees << "°)";
  } else if (torso_and_limbs.max_degrees > aims.max_dihedral_degrees) {
    const Eigen::Vector3d& at = torso_and_limbs.worst_edge_midpoint;
    reason << "largest torso/limb dihedral " << torso_and_limbs.max_degrees << "° above "
           << aims.max_dihedral_degrees << "°, at (" << at.x() << ", " << at.y() << ", " << at.z()
           << ") m";
  } else if (torso_and_limbs.p999_degrees > aims.dihedral_p999_degrees) {
    reason << "99.9th percentile torso/limb dihedral " << torso_and_limbs.p999_degrees << "° above "
           << aims.dihedral_p999_degrees << "°";
  } else {
    for (size_t l = 0; l < kSectionLevels.size(); ++l) {
      if (section_turn_degrees[l] > aims.max_section_turn_degrees) {
        reason << "torso section at " << kSectionLevels[l] << " of stature turns "
               << section_turn_degrees[l] << "° in " << 100 * kSectionTurnWindow << " cm, above "
               << aims.max_section_turn_degrees << "°";
        break;
      }
    }
  }
  if (why) *why = reason.str();
  return reason.str().empty();
}

std::string SurfaceQuality::BriefReport() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1);
  out << "dihedral angles (max / 99.9th percentile, degrees; folded edges above "
      << kFoldedDihedralDegrees << "°):\n";
  const Eigen::Vector3d& w = torso_and_limbs.worst_edge_midpoint;
  out << "  torso+limbs " << torso_and_limbs.max_degrees << " / " << torso_and_limbs.p999_degrees
      << ", " << torso_and_limbs.folded << " folded; sharpest at (" << std::setprecision(3) << w.x()
      << ", " << w.y() << ", " << w.z() << ") m\n"
      << std::setprecision(1);
  for (int g = 0; g < kNumChartGroups; ++g) {
    out << "  " << ChartGroupName(static_cast<ChartGroup>(g)) << " " << groups[g].max_degrees
        << " / " << groups[g].p999_degrees << ", " << groups[g].folded << " folded\n";
  }
  out << "torso section's sharpest turn in " << 100 * kSectionTurnWindow << " cm of outline:";
  for (size_t l = 0; l < kSectionLevels.size(); ++l) {
    out << (l ? ", " : " ") << std::setprecision(2) << kSectionLevels[l] << " of stature "
        << std::setprecision(1) << section_turn_degrees[l] << "°";
  }
  out << "\n";
  return out.str();
}

}  // namespace d3p
