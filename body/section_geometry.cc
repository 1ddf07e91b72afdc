#include "body/section_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>

namespace d3p {
namespace {

// > 0 when o → a → b turns left.
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}
// The order the monotone chain sorts by, and starts its hull at.
bool LowerLeft(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
}

}  // namespace

std::vector<Eigen::Vector2d> PlaneSection(const std::vector<Eigen::Vector3d>& v,
                                          const std::vector<std::array<int, 3>>& triangles,
                                          const std::vector<bool>& include,
                                          const Eigen::Vector3d& point,
                                          const Eigen::Vector3d& normal) {
  const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
  std::vector<Eigen::Vector2d> points;
  for (size_t t = 0; t < triangles.size(); ++t) {
    if (!include[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& a = v[triangles[t][k]];
      const Eigen::Vector3d& b = v[triangles[t][(k + 1) % 3]];
      const double da = normal.dot(a - point), db = normal.dot(b - point);
      if ((da < 0) == (db < 0)) continue;
      const Eigen::Vector3d x = EdgeCut(a, b, da, db) - point;
      points.emplace_back(e1.dot(x), e2.dot(x));
    }
  }
  return points;
}

std::vector<Eigen::Vector2d> HorizontalSection(const std::vector<Eigen::Vector3d>& v,
                                               const std::vector<std::array<int, 3>>& triangles,
                                               const std::vector<bool>& include, double z) {
  return PlaneSection(v, triangles, include, Eigen::Vector3d(0, 0, z), Eigen::Vector3d::UnitZ());
}

void ConvexHullInto(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull) {
  std::vector<Eigen::Vector2d>& p = *points;
  hull->clear();
  if (p.size() < 3) {
    hull->assign(p.begin(), p.end());
    return;
  }
  std::sort(p.begin(), p.end(), LowerLeft);
  std::vector<Eigen::Vector2d>& h = *hull;
  h.resize(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);  // the last point repeats the first
}

void AppendPolylineHull(const Eigen::Vector2d* p, size_t n, std::vector<Eigen::Vector2d>* hull,
                        std::vector<Eigen::Vector2d>* scratch,
                        std::vector<Eigen::Vector2d>* passed_over) {
  if (n == 0) return;
  // The first two distinct points, widened to the extremes of any collinear
  // run that follows, then the first point off their line.
  size_t i = 1;
  while (i < n && p[i] == p[0]) ++i;
  if (i == n) {
    hull->push_back(p[0]);
    return;
  }
  Eigen::Vector2d a = p[0], b = p[i];
  for (++i; i < n && cross(a, b, p[i]) == 0; ++i) {
    const double t = (p[i] - a).dot(b - a);
    if (t > (b - a).squaredNorm()) {
      b = p[i];
    } else if (t < 0) {
      a = p[i];
    }
  }
  if (i == n) {
    hull->push_back(a);
    hull->push_back(b);
    return;
  }
  // A deque d[bottom..top], counter-clockwise, with d[bottom] == d[top]: the
  // hull of the points so far; each new point outside it is pushed at both
  // ends after popping the vertices it hides.
  std::vector<Eigen::Vector2d>& d = *scratch;
  d.resize(2 * n + 4);
  Eigen::Vector2d* q = d.data();
  size_t bottom = n + 1, top = bottom + 3;
  const bool left = cross(a, b, p[i]) > 0;
  q[bottom] = q[top] = p[i];
  q[bottom + 1] = left ? a : b;
  q[bottom + 2] = left ? b : a;
  for (++i; i < n; ++i) {
    const Eigen::Vector2d& x = p[i];
    if (cross(q[top - 1], q[top], x) > 0 && cross(q[bottom], q[bottom + 1], x) > 0) {
      if (passed_over) passed_over->push_back(x);
      continue;
    }
    while (top > bottom + 1 && cross(q[top - 1], q[top], x) <= 0) --top;
    q[++top] = x;
    while (bottom + 1 < top && cross(x, q[bottom], q[bottom + 1]) <= 0) ++bottom;
    q[--bottom] = x;
  }
  hull->insert(hull->end(), q + bottom, q + top);
}

void TautPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& inside,
              std::vector<size_t>* touched) {
  touched->clear();
  // Which way the path bends round `inside`: the sign of its swept area.
  double around = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) around += cross(inside, path[k], path[k + 1]);
  // The last touched point is in a hollow when the tape from the one before
  // it to the next point passes on the body's side of it.
  std::vector<size_t>& t = *touched;
  for (size_t k = 0; k < path.size(); ++k) {
    while (t.size() >= 2 && cross(path[t[t.size() - 2]], path[t.back()], path[k]) * around < 0)
      t.pop_back();
    t.push_back(k);
  }
}

bool IsConvexHullOf(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d* p, size_t n) {
  const size_t h = hull.size();
  if (h < 3) return n == 0 && h == 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : hull) c += q;
  c /= static_cast<double>(h);
  // Left turns only, and once round c: one edge crosses the ray from c along +x.
  size_t crossings = 0;
  for (size_t k = 0; k < h;
       ++k) {  // (indices wrapped by comparison: a division per vertex cost more than the test)
    const size_t k1 = k + 1 == h ? 0 : k + 1, k2 = k1 + 1 == h ? 0 : k1 + 1;
    const Eigen::Vector2d& a = hull[k];
    const Eigen::Vector2d& b = hull[k1];
    if (cross(a, b, hull[k2]) <= 0) return false;
    crossings += a.y() < c.y() && b.y() >= c.y() && cross(a, b, c) > 0;
  }
  if (crossings != 1) return false;
  if (n == 0) return true;
  // A point may lie outside an edge by rounding: 1e-13 of the edge's length.
  thread_local std::vector<double> slack;
  slack.resize(h);
  for (size_t k = 0; k < h; ++k)
    slack[k] = -1e-13 * (hull[k + 1 == h ? 0 : k + 1] - hull[k]).norm();
  // Each point is tested against the edge of the sector (seen from the
  // centroid c) that it lies in; the sector moves little from one point to
  // the next, so it is searched from the last one.
  size_t j = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& q = p[i];
    auto after = [h](size_t k) { return k + 1 == h ? 0 : k + 1; };
    size_t steps = 0;
    while (cross(c, hull[after(j)], q) >= 0 && steps++ < h) j = after(j);
    while (cross(c, hull[j], q) < 0 && steps++ < 2 * h) j = j == 0 ? h - 1 : j - 1;
    if (steps >= 2 * h) {  // q at c (or a degenerate polygon): test it against every edge
      for (size_t k = 0; k < h; ++k) {
        if (cross(hull[k], hull[after(k)], q) < slack[k]) return false;
      }
      continue;
    }
    if (cross(hull[j], hull[after(j)], q) < slack[j]) return false;
  }
  return true;
}

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::vector<Eigen::Vector2d> hull;
  ConvexHullInto(&p, &hull);
  return hull;
}

void StartAtLowerLeft(std::vector<Eigen::Vector2d>* hull) {
  std::rotate(hull->begin(), std::min_element(hull->begin(), hull->end(), LowerLeft), hull->end());
}

double HullPerimeter(const std::vector<Eigen::Vector2d>& hull) {
  double perimeter = 0;
  for (size_t i = 0; i < hull.size(); ++i)
    perimeter += (hull[i + 1 == hull.size() ? 0 : i + 1] - hull[i]).norm();
  return perimeter;
}

double ConvexPerimeter(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 2) return 0;
  return HullPerimeter(ConvexHull(std::move(p)));
}

}  // namespace d3p
