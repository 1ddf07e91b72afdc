#include "solver/chart_lookup.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace d3p {
namespace {

// Barycentric weights of p in the triangle (a, b, c); nullopt for a degenerate triangle.
std::optional<Eigen::Vector3d> Barycentric(const std::array<Eigen::Vector2d, 3>& t,
                                           const Eigen::Vector2d& p) {
  const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0], d = p - t[0];
  const double det = e1.x() * e2.y() - e1.y() * e2.x();
  if (std::abs(det) < 1e-14) return std::nullopt;
  const double w1 = (d.x() * e2.y() - d.y() * e2.x()) / det;
  const double w2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
  return Eigen::Vector3d(1 - w1 - w2, w1, w2);
}

}  // namespace

ChartLookup::ChartLookup(const BodyModel& model, int cells) : cells_(cells) {
  D3P_REQUIRE(cells >= 1 && cells <= 4096) << "chart lookup: cells must lie in [1, 4096]";
  const int faces = model.num_triangles();
  corner_uvs_.resize(size_t(faces));
  std::vector<std::vector<std::vector<int>>> lists(
      kNumCharts + 1, std::vector<std::vector<int>>(size_t(cells) * size_t(cells)));
  for (int f = 0; f < faces; ++f) {
    for (int k = 0; k < 3; ++k)
      corner_uvs_[size_t(f)][size_t(k)] = model.corner_uvs[size_t(f)][size_t(k)].cast<double>();
    const int chart = model.triangle_charts[size_t(f)];
    if (chart < 1 || chart > kNumCharts) continue;
    Eigen::Vector2d lo = corner_uvs_[size_t(f)][0], hi = lo;
    for (const Eigen::Vector2d& c : corner_uvs_[size_t(f)]) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    const auto cell = [&](double t) {
      return std::clamp(int(std::floor(t * cells)), 0, cells - 1);
    };
    for (int y = cell(lo.y()); y <= cell(hi.y()); ++y) {
      for (int x = cell(lo.x()); x <= cell(hi.x()); ++x) {
        lists[size_t(chart)][size_t(y) * size_t(cells) + size_t(x)].push_back(f);
      }
    }
  }
  cell_start_.resize(kNumCharts + 1);
  cell_faces_.resize(kNumCharts + 1);
  for (int c = 0; c <= kNumCharts; ++c) {
    std::vector<int>& start = cell_start_[size_t(c)];
    start.push_back(0);
    for (const std::vector<int>& l : lists[size_t(c)]) {
      cell_faces_[size_t(c)].insert(cell_faces_[size_t(c)].end(), l.begin(), l.end());
      start.push_back(int(cell_faces_[size_t(c)].size()));
    }
  }
}

std::optional<SurfacePoint> ChartLookup::Find(int chart, const Eigen::Vector2d& uv) const {
  if (chart < 1 || chart > kNumCharts || !uv.allFinite()) return std::nullopt;
  const int x = std::clamp(int(std::floor(uv.x() * cells_)), 0, cells_ - 1);
  const int y = std::clamp(int(std::floor(uv.y() * cells_)), 0, cells_ - 1);
  const std::vector<int>& start = cell_start_[size_t(chart)];
  const std::vector<int>& faces = cell_faces_[size_t(chart)];
  const size_t cell = size_t(y) * size_t(cells_) + size_t(x);
  // The face containing uv, else the one it lies least outside of (UV seams
  // and rounding of 8-bit UVs put some samples just off every face).
  SurfacePoint best;
  double best_outside = 1e-3;
  for (int i = start[cell]; i < start[cell + 1]; ++i) {
    const int f = faces[size_t(i)];
    const std::optional<Eigen::Vector3d> w = Barycentric(corner_uvs_[size_t(f)], uv);
    if (!w) continue;
    const double outside = -std::min(0.0, w->minCoeff());
    if (outside < best_outside) {
      best_outside = outside;
      best.face = f;
      best.weights = w->cwiseMax(0) / w->cwiseMax(0).sum();
      if (outside == 0) break;
    }
  }
  if (best.face < 0) return std::nullopt;
  return best;
}

}  // namespace d3p
