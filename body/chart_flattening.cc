#include "body/chart_flattening.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

#include "body/body_model.h"
#include "core/error.h"

namespace d3p {

namespace {

struct ChartMesh {
  std::vector<int> triangles;  // global triangle ids
  std::vector<int> local_of;   // global vertex → local, −1
  std::vector<int> global;     // local → global vertex
  std::vector<std::vector<int>>
      loops;  // boundary loops, local vertex ids, in boundary-halfedge order
};

ChartMesh ExtractChart(int num_vertices, const Triangles& triangles,
                       const std::vector<std::uint8_t>& charts, int chart) {
  ChartMesh m;
  m.local_of.assign(num_vertices, -1);
  std::unordered_map<std::uint64_t, int> edge_count;
  auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
  };
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (charts[t] != chart) continue;
    m.triangles.push_back(static_cast<int>(t));
    for (int k = 0; k < 3; ++k) {
      const int g = triangles[t][k];
      if (m.local_of[g] < 0) {
        m.local_of[g] = static_cast<int>(m.global.size());
        m.global.push_back(g);
      }
      ++edge_count[key(triangles[t][k], triangles[t][(k + 1) % 3])];
    }
  }
  // Boundary halfedges: a→b whose twin b→a is not in the chart.
  std::unordered_map<int, int> next;
  for (int t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      if (!edge_count.count(key(b, a))) next[m.local_of[a]] = m.local_of[b];
    }
  }
  std::vector<int> starts;
  for (const auto& [a, b] : next) starts.push_back(a);
  std::sort(starts.begin(), starts.end());
  std::vector<bool> used(m.global.size(), false);
  for (int s : starts) {
    if (used[s]) continue;
    std::vector<int> loop;
    for (int x = s; !used[x]; x = next.count(x) ? next[x] : s) {
      used[x] = true;
      loop.push_back(x);
      if (!next.count(x)) break;
    }
    m.loops.push_back(loop);
  }
  std::sort(m.loops.begin(), m.loops.end(),
            [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return m;
}

double Angle(const Eigen::Vector3d& at, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = (a - at).normalized(), w = (b - at).normalized();
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

constexpr int kStretchIterations = 10;

double SignedUvArea(const std::array<Eigen::Vector2f, 3>& uv) {
  const Eigen::Vector2f a = uv[1] - uv[0], b = uv[2] - uv[0];
  return 0.5 * (static_cast<double>(a.x()) * b.y() - static_cast<double>(a.y()) * b.x());
}

// Tutte / mean-value flattening of one disk-like chart; UVs per local vertex.
// For a chart that is its own mirror image (`vertex_mirror` non-null), the
// boundary starts on the midline, which makes the solution mirror-symmetric:
// mirrored points get (u, 1 − v).
std::vector<Eigen::Vector2d> FlattenChart(const std::vector<Eigen::Vector3d>& v,
                                          const Triangles& triangles, const ChartMesh& m,
                                          const std::vector<int>* vertex_mirror) {
  const int n = static_cast<int>(m.global.size());
  std::vector<Eigen::Vector2d> uv(n, Eigen::Vector2d::Zero());
  if (m.loops.empty()) return uv;
  const std::vector<int>& loop = m.loops[0];
  // Ellipse axes from the chart's area A and boundary length P as a rectangle a × b.
  double area = 0, perimeter = 0;
  for (int t : m.triangles)
    area += 0.5 * (v[triangles[t][1]] - v[triangles[t][0]])
                      .cross(v[triangles[t][2]] - v[triangles[t][0]])
                      .norm();
  for (size_t i = 0; i < loop.size(); ++i)
    perimeter += (v[m.global[loop[(i + 1) % loop.size()]]] - v[m.global[loop[i]]]).norm();
  const double half = perimeter / 2, disc = half * half - 4 * area;
  const double a = disc > 0 ? (half + std::sqrt(disc)) / 2 : half / 2,
               b = std::max(disc > 0 ? (half - std::sqrt(disc)) / 2 : half / 2, 0.2 * a);
  // Start at the boundary vertex farthest along the chart's principal axis.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int g : m.global) mean += v[g];
  mean /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int g : m.global) cov += (v[g] - mean) * (v[g] - mean).transpose();
  const Eigen::Vector3d axis =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
  size_t start = loop.size();
  for (size_t i = 0; i < loop.size(); ++i) {
    const int g = m.global[loop[i]];
    if (vertex_mirror && (*vertex_mirror)[g] != g) continue;
    if (start == loop.size() || axis.dot(v[g]) > axis.dot(v[m.global[loop[start]]])) start = i;
  }
  D3P_REQUIRE(start < loop.size()) << "a symmetric chart's boundary has no vertex on the midline";
  // Arc-length parameterisation of the boundary curve, by a fine polyline.
  constexpr int kSamples = 4096;
  std::vector<double> arc(kSamples + 1, 0.0);
  // An ellipse: strictly convex, as Tutte's theorem needs. (A superellipse
  // closer to a rectangle distorted more: the jagged chart ends crowd its corners.)
  auto point = [&](double phi) { return Eigen::Vector2d(a * std::cos(phi), b * std::sin(phi)); };
  for (int s = 1; s <= kSamples; ++s)
    arc[s] = arc[s - 1] + (point(2 * std::numbers::pi * s / kSamples) -
                           point(2 * std::numbers::pi * (s - 1) / kSamples))
                              .norm();
  std::vector<bool> on_boundary(n, false);
  double walked = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const int local = loop[(start + i) % loop.size()];
    const double target = walked / perimeter * arc[kSamples];
    const int s = static_cast<int>(std::lower_bound(arc.begin(), arc.end(), target) - arc.begin());
    const int s0 = std::max(s - 1, 0);
    const double f = arc[s] > arc[s0] ? (target - arc[s0]) / (arc[s] - arc[s0]) : 0;
    uv[local] = point(2 * std::numbers::pi * (s0 + f) / kSamples);
    on_boundary[local] = true;
    walked += (v[m.global[loop[(start + i + 1) % loop.size()]]] - v[m.global[local]]).norm();
  }
  // Mean-value weights for the interior: w_ij = (tan(γ/2) + tan(δ/2)) / |v_i − v_j|,
  // as (interior vertex, neighbour, weight) half-edge terms.
  struct Term {
    int i, j;
    double w;
  };
  std::vector<Term> terms;
  for (int t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int gi = triangles[t][k], gj = triangles[t][(k + 1) % 3],
                gk = triangles[t][(k + 2) % 3];
      const int i = m.local_of[gi];
      if (on_boundary[i]) continue;
      const double half_tan = std::tan(Angle(v[gi], v[gj], v[gk]) / 2);
      for (const int gn : {gj, gk})
        terms.push_back({i, m.local_of[gn], half_tan / (v[gn] - v[gi]).norm()});
    }
  }
  // Solves the convex-combination system for the current weights.
  const std::vector<Eigen::Vector2d> boundary_uv = uv;
  auto solve = [&](const std::vector<double>& scale) {
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::VectorXd bu = Eigen::VectorXd::Zero(n), bv = Eigen::VectorXd::Zero(n);
    std::vector<double> diagonal(n, 0.0);
    for (const Term& term : terms) {
      const double weight = term.w / scale[term.j];
      diagonal[term.i] += weight;
      if (on_boundary[term.j]) {
        bu[term.i] += weight * boundary_uv[term.j].x();
        bv[term.i] += weight * boundary_uv[term.j].y();
      } else {
        entries.emplace_back(term.i, term.j, -weight);
      }
    }
    for (int i = 0; i < n; ++i) {
      entries.emplace_back(i, i, on_boundary[i] ? 1.0 : diagonal[i]);
      if (on_boundary[i]) {
        bu[i] = boundary_uv[i].x();
        bv[i] = boundary_uv[i].y();
      }
    }
    Eigen::SparseMatrix<double> system(n, n);
    system.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseLU<Eigen::SparseMatrix<double>> solver;
    solver.compute(system);
    D3P_REQUIRE(solver.info() == Eigen::Success) << "chart flattening: factorisation failed";
    const Eigen::VectorXd su = solver.solve(bu), sv = solver.solve(bv);
    std::vector<Eigen::Vector2d> out(n);
    for (int i = 0; i < n; ++i) out[i] = Eigen::Vector2d(su[i], sv[i]);
    return out;
  };
  // Stretch-minimising reweighting (Yoshizawa, Belyaev & Seidel 2004): divide
  // each neighbour's weight by its L2 stretch (Sander et al. 2001) and solve
  // again. The weights stay positive, so every iterate is fold-free.
  auto vertex_stretch = [&](const std::vector<Eigen::Vector2d>& p, double* total) {
    std::vector<double> num(n, 0.0), den(n, 0.0);
    double uv_area = 0, area = 0, sum = 0;
    for (int t : m.triangles) {
      const int i0 = m.local_of[triangles[t][0]], i1 = m.local_of[triangles[t][1]],
                i2 = m.local_of[triangles[t][2]];
      const Eigen::Vector2d &p0 = p[i0], &p1 = p[i1], &p2 = p[i2];
      const double a2 = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
      const Eigen::Vector3d &q0 = v[triangles[t][0]], &q1 = v[triangles[t][1]],
                            &q2 = v[triangles[t][2]];
      const double area3 = 0.5 * (q1 - q0).cross(q2 - q0).norm();
      if (std::abs(a2) < 1e-300) continue;
      const Eigen::Vector3d ss =
          (q0 * (p1.y() - p2.y()) + q1 * (p2.y() - p0.y()) + q2 * (p0.y() - p1.y())) / a2;
      const Eigen::Vector3d st =
          (q0 * (p2.x() - p1.x()) + q1 * (p0.x() - p2.x()) + q2 * (p1.x() - p0.x())) / a2;
      const double l2 = 0.5 * (ss.squaredNorm() + st.squaredNorm());
      for (int i : {i0, i1, i2}) {
        num[i] += area3 * l2;
        den[i] += area3;
      }
      sum += area3 * l2;
      area += area3;
      uv_area += 0.5 * std::abs(a2);
    }
    *total = std::sqrt(sum / area) * std::sqrt(uv_area / area);
    std::vector<double> sigma(n, 1.0);
    for (int i = 0; i < n; ++i) {
      if (den[i] > 0) sigma[i] = std::sqrt(num[i] / den[i]);
    }
    return sigma;
  };
  std::vector<double> scale(n, 1.0);
  std::vector<Eigen::Vector2d> best = solve(scale);
  double best_stretch = 0;
  std::vector<double> sigma = vertex_stretch(best, &best_stretch);
  for (int it = 0; it < kStretchIterations; ++it) {
    for (int i = 0; i < n; ++i) scale[i] *= sigma[i];
    const std::vector<Eigen::Vector2d> next = solve(scale);
    double stretch = 0;
    sigma = vertex_stretch(next, &stretch);
    if (!(stretch < best_stretch)) break;
    best = next;
    best_stretch = stretch;
  }
  const std::vector<double>& u = [&] {
    static thread_local std::vector<double> x;
    x.clear();
    for (const auto& p : best) x.push_back(p.x());
    return x;
  }();
  std::vector<double> w;
  for (const auto& p : best) w.push_back(p.y());
  for (int i = 0; i < n; ++i) uv[i] = Eigen::Vector2d(0.5 + 0.49 * u[i] / a, 0.5 + 0.49 * w[i] / b);
  return uv;
}

}  // namespace

std::vector<ChartUvStats> MeasureCharts(const std::vector<Eigen::Vector3d>& v,
                                        const Triangles& triangles,
                                        const std::vector<std::uint8_t>& charts,
                                        const std::vector<std::array<Eigen::Vector2f, 3>>& uvs) {
  std::vector<ChartUvStats> stats;
  const auto neighbours = TriangleNeighbours(static_cast<int>(v.size()), triangles);
  for (int c = 1; c <= kNumCharts; ++c) {
    ChartUvStats s;
    s.chart = c;
    const ChartMesh m = ExtractChart(static_cast<int>(v.size()), triangles, charts, c);
    s.triangles = static_cast<int>(m.triangles.size());
    s.boundary_loops = static_cast<int>(m.loops.size());
    // Connected pieces over shared edges.
    std::unordered_map<int, int> seen;
    for (int t : m.triangles) {
      if (seen.count(t)) continue;
      ++s.components;
      std::vector<int> stack = {t};
      seen[t] = 1;
      while (!stack.empty()) {
        const int x = stack.back();
        stack.pop_back();
        for (int nb : neighbours[x]) {
          if (nb >= 0 && charts[nb] == c && !seen.count(nb)) {
            seen[nb] = 1;
            stack.push_back(nb);
          }
        }
      }
    }
    double uv_total = 0, area_total = 0, signed_total = 0;
    std::vector<double> uv_area, area;
    for (int t : m.triangles) {
      const double su = SignedUvArea(uvs[t]);
      signed_total += su;
      uv_area.push_back(std::abs(su));
      area.push_back(0.5 * (v[triangles[t][1]] - v[triangles[t][0]])
                               .cross(v[triangles[t][2]] - v[triangles[t][0]])
                               .norm());
      uv_total += uv_area.back();
      area_total += area.back();
    }
    std::vector<double> ratio;
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      const double su = SignedUvArea(uvs[m.triangles[i]]);
      if (su == 0 || (su > 0) != (signed_total > 0)) ++s.flipped;
      ratio.push_back((uv_area[i] / uv_total) / (area[i] / area_total));
    }
    if (!ratio.empty()) {
      std::sort(ratio.begin(), ratio.end());
      s.area_ratio_p01 = ratio[ratio.size() / 100];
      s.area_ratio_p99 = ratio[ratio.size() - 1 - ratio.size() / 100];
      s.within_factor_4 =
          static_cast<double>(std::count_if(ratio.begin(), ratio.end(),
                                            [](double r) { return r >= 0.25 && r <= 4; })) /
          static_cast<double>(ratio.size());
    }
    stats.push_back(s);
  }
  return stats;
}

std::vector<std::array<Eigen::Vector2f, 3>> ParameterizeCharts(
    const std::vector<Eigen::Vector3d>& v, const Triangles& triangles,
    const std::vector<std::uint8_t>& charts, const std::vector<int>& vertex_mirror,
    const std::vector<int>& triangle_mirror, std::vector<ChartUvStats>* stats) {
  const int nv = static_cast<int>(v.size());
  std::vector<std::array<Eigen::Vector2f, 3>> uvs(triangles.size());
  std::vector<bool> done(triangles.size(), false);
  for (int c = 1; c <= kNumCharts; ++c) {
    const int twin = FlippedChart(c);
    // Left and central charts are flattened; right ones copy their twin below.
    if (ChartName(c).find("right") != std::string_view::npos) continue;
    const ChartMesh m = ExtractChart(nv, triangles, charts, c);
    if (m.triangles.empty()) continue;
    const std::vector<Eigen::Vector2d> local =
        FlattenChart(v, triangles, m, c == twin ? &vertex_mirror : nullptr);
    double signed_area = 0;
    for (int t : m.triangles) {
      for (int k = 0; k < 3; ++k) uvs[t][k] = local[m.local_of[triangles[t][k]]].cast<float>();
      signed_area += SignedUvArea(uvs[t]);
    }
    for (int t : m.triangles) {
      if (signed_area < 0) {
        for (auto& p : uvs[t]) p.y() = 1.0f - p.y();  // counter-clockwise in UV, as on the surface
      }
      done[t] = true;
    }
  }
  // Right charts: the mirrored triangle's UV at the mirrored corner.
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (done[t]) continue;
    const int m = triangle_mirror[t];
    D3P_REQUIRE(m >= 0 && done[m])
        << "triangle " << t << " (chart " << int(charts[t]) << ") has no flattened mirror image";
    for (int k = 0; k < 3; ++k) {
      const int mv = vertex_mirror[triangles[t][k]];
      for (int q = 0; q < 3; ++q) {
        if (triangles[m][q] == mv) uvs[t][k] = uvs[m][q];
      }
    }
  }
  if (stats) *stats = MeasureCharts(v, triangles, charts, uvs);
  return uvs;
}

}  // namespace d3p
