#pragma once

// Plane sections, convex hulls and taut tapes: the geometry the tape and
// caliper measurements are made of. A girth is the convex perimeter of the
// body's section by a measuring plane (a tape bridges concavities); a tape
// laid over the skin between landmarks is pulled taut across its hollows.
// Lengths in the units of the points given.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <vector>

namespace d3p {

// Where the plane cuts the edge from a to b, whose signed distances from the
// plane are da and db (of opposite signs): interpolated from a. Every plane
// section in d3p is made of these points.
inline Eigen::Vector3d EdgeCut(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double da,
                               double db) {
  return a + da / (da - db) * (b - a);
}

// The horizontal section of the triangles with `include[t]` at height z, as
// 2D points in the plane; the perimeter of their 2D convex hull.
std::vector<Eigen::Vector2d> HorizontalSection(const std::vector<Eigen::Vector3d>& vertices,
                                               const std::vector<std::array<int, 3>>& triangles,
                                               const std::vector<bool>& include, double z);
// The section by any plane (through `point`, unit `normal`), as 2D points in
// an orthonormal basis of the plane.
std::vector<Eigen::Vector2d> PlaneSection(const std::vector<Eigen::Vector3d>& vertices,
                                          const std::vector<std::array<int, 3>>& triangles,
                                          const std::vector<bool>& include,
                                          const Eigen::Vector3d& point,
                                          const Eigen::Vector3d& normal);
double ConvexPerimeter(std::vector<Eigen::Vector2d> points);
// The perimeter of a hull as the functions below give it (two points: there and back).
double HullPerimeter(const std::vector<Eigen::Vector2d>& hull);
// The convex hull (counter-clockwise, not closed) by Andrew's monotone chain.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);
// The same into `hull`, reordering `points` (by x, then y) in place: no
// allocation once the buffers have grown.
void ConvexHullInto(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull);
// Rotates a counter-clockwise hull to start where the monotone chain starts
// it (the lowest x, then y), so perimeters sum in the same order.
void StartAtLowerLeft(std::vector<Eigen::Vector2d>* hull);
// The convex hull (counter-clockwise, not closed) of a simple polyline, open
// or closed, in linear time without sorting (Melkman 1987): the points of a
// plane section taken in order along its curve. Appends to `hull`;
// `scratch` is the deque's buffer. On a polyline that crosses itself the
// result may miss points: check it with IsConvexHullOf. Only the points it
// passed over as inside can be missed (every other point it took in grows
// the hull to the hull of the hull and that point), so these are appended
// to `passed_over` (optional), for a check of them alone.
void AppendPolylineHull(const Eigen::Vector2d* points, size_t count,
                        std::vector<Eigen::Vector2d>* hull, std::vector<Eigen::Vector2d>* scratch,
                        std::vector<Eigen::Vector2d>* passed_over = nullptr);
// Whether `hull` is the convex hull of `points`, among which it lies: a
// polygon turning left at every vertex, winding once, that contains every
// point (to within 1e-13 of its edges' length units). In time linear in the
// number of points when consecutive points lie close together, as along a
// section's curve.
bool IsConvexHullOf(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d* points,
                    size_t count);

// A tape pulled taut along a path over the skin, in the plane it lies in:
// it bridges the path's hollows and touches only where the path bends round
// the body. `path` in order along the tape, `inside` any point on the
// body's side of it (the path bends round it, overall). Gives the indices
// of the points the tape touches, the ends always among them: the one-sided
// hull of the path by a stack, in linear time.
void TautPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& inside,
              std::vector<size_t>* touched);

}  // namespace d3p
