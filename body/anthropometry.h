#pragma once

// Tape and caliper primitives on a body mesh, and the measurements the
// default model is proportioned on (the ANSUR II columns of issue 3; the
// shape-from-measurements module defines all 44 on the same primitives).
// Heights are from the floor (the lowest vertex), girths are convex
// perimeters of a horizontal cross-section (a tape bridges concavities).

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "body/body_model.h"

namespace d3p {

// The horizontal section of the triangles with `include[t]` at height z, as
// 2D points in the plane; the perimeter of their 2D convex hull.
std::vector<Eigen::Vector2d> HorizontalSection(const std::vector<Eigen::Vector3d>& vertices,
                                               const std::vector<std::array<int, 3>>& triangles,
                                               const std::vector<bool>& include, double z);
// The section by any plane (through `point`, unit `normal`), as 2D points in
// an orthonormal basis of the plane.
std::vector<Eigen::Vector2d> PlaneSection(const std::vector<Eigen::Vector3d>& vertices,
                                          const std::vector<std::array<int, 3>>& triangles, const std::vector<bool>& include,
                                          const Eigen::Vector3d& point, const Eigen::Vector3d& normal);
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
void AppendPolylineHull(const Eigen::Vector2d* points, size_t count, std::vector<Eigen::Vector2d>* hull,
                        std::vector<Eigen::Vector2d>* scratch, std::vector<Eigen::Vector2d>* passed_over = nullptr);
// Whether `hull` is the convex hull of `points`, among which it lies: a
// polygon turning left at every vertex, winding once, that contains every
// point (to within 1e-13 of its edges' length units). In time linear in the
// number of points when consecutive points lie close together, as along a
// section's curve.
bool IsConvexHullOf(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d* points, size_t count);

// A tape pulled taut along a path over the skin, in the plane it lies in:
// it bridges the path's hollows and touches only where the path bends round
// the body. `path` in order along the tape, `inside` any point on the
// body's side of it (the path bends round it, overall). Gives the indices
// of the points the tape touches, the ends always among them: the one-sided
// hull of the path by a stack, in linear time.
void TautPath(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& inside, std::vector<size_t>* touched);

// Charts of the torso, legs and head (everything but arms and hands), per triangle.
std::vector<bool> TrunkAndLegTriangles(const BodyModel& model);

// The proportioning measurements (millimetres, ANSUR II column names) of
// posed vertices of `model` (rest pose): stature, crotchheight,
// acromialheight, biacromialbreadth, sleeveoutseam, chestcircumference,
// waistcircumference, buttockcircumference. Uses the landmarks
// crotch, left/right_acromion, left_radiale, left_stylion, bust_point,
// omphalion, buttock_point.
std::map<std::string, double> ProportionMeasurements(const BodyModel& model, const std::vector<Eigen::Vector3d>& vertices);

// The shared ANSUR II split's two files in `ansur_dir`, men first.
std::array<std::filesystem::path, 2> AnsurSharedFiles(const std::filesystem::path& ansur_dir);

// Column means (mm) over every subject of the ANSUR II CSV files (both sexes
// pooled); throws d3p::Error naming the file, column or row on bad input.
std::map<std::string, double> AnsurPooledMeans(const std::vector<std::filesystem::path>& csv_files,
                                               const std::vector<std::string>& columns, int* subjects = nullptr);
// Floor-to-landmark height over stature at the pooled means of the shared
// ANSUR II split, for the columns of the landmarks without a sharp feature
// on the template, which the model places at that ratio: cervicaleheight,
// suprasternaleheight, axillaheight, tenthribheight, iliocristaleheight,
// trochanterionheight. Throws d3p::Error naming any other column.
double AnsurMeanHeightRatio(std::string_view column);
// The pooled means behind those ratios (mm), stature first.
std::span<const std::pair<const char*, double>> AnsurMeanLandmarkHeights();

// Per column, the given percentile (0..100) over the subjects of one file.
std::map<std::string, double> AnsurPercentiles(const std::filesystem::path& csv_file,
                                               const std::vector<std::string>& columns, double percentile);

}  // namespace d3p
