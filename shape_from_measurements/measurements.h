#pragma once

// The 44 tape and caliper measurements of DESIGN.md §5 on a body model in
// its rest A-pose, named after the ANSUR II columns, in millimetres. Each
// is defined in docs/measurements.md: heights are vertical distances of a
// landmark from the floor (the lowest sole vertex); girths are convex
// perimeters of the body's section by a measuring plane (a tape bridges
// concavities); lengths are distances between landmarks or polylines over the
// skin; breadths and depths are caliper extents of a section.
//
// A BodyMeasurer fixes everything that depends only on the mesh's topology
// once (landmark vertices, the triangles near each measuring plane, skin
// paths as vertex chains), so measuring a shape reads only a few thousand
// vertices (required_vertices()).

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"

namespace d3p {

inline constexpr int kNumMeasurements = 44;
using MeasurementVector = std::array<double, kNumMeasurements>;  // millimetres

enum class MeasurementType { kHeight, kGirth, kLength, kBreadth };

struct MeasurementInfo {
  const char* name;  // ANSUR II column
  MeasurementType type;
  // The smallest and largest value among the 4,045 subjects of the shared
  // ANSUR II split (mm): input outside [0.75·min, 1.25·max] is rejected.
  double ansur_min, ansur_max;
  const char* definition;  // on the model, one line (docs/measurements.md has the long form)
};

// In DESIGN.md §5 order: 14 heights, 13 girths, 9 lengths, 8 breadths and depths.
const std::array<MeasurementInfo, kNumMeasurements>& Measurements();
int FindMeasurement(std::string_view name);  // −1 when unknown
std::string MeasurementNameList();           // "stature, acromialheight, …"

// What a measurement draws on the body, for pictures: a closed tape loop, an
// open tape path, or the two points of a caliper or height rod.
struct MeasurementGeometry {
  enum Kind { kLoop, kPath, kCaliper } kind = kPath;
  std::vector<Eigen::Vector3d> points;
};

class BodyMeasurer {
 public:
  // Precomputes on `model`'s rest mesh; `model` must outlive the measurer.
  // A plane cuts only the triangles within about 1.5 cm of it at rest (times
  // `band_scale`): the plane moves with its landmarks, so the triangles it
  // cuts change little with the shape (a test holds this over ±3σ shapes).
  explicit BodyMeasurer(const BodyModel& model, double band_scale = 1.0);

  // All 44 of a rest-pose body: `vertices` and `joints` (skeleton joint
  // positions) as BodyEvaluator gives them for θ = 0; only
  // required_vertices() of `vertices` are read.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3d>& joints) const;
  // The same, with each measurement's geometry.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3d>& joints,
                            std::array<MeasurementGeometry, kNumMeasurements>* geometry) const;

  const std::vector<int>& required_vertices() const { return required_; }

  // No shape in the fit's ±4σ box makes a mesh edge longer than
  // kEdgeStretch times its rest length plus kEdgeSlack (metres; tested): a
  // band corner further than that from the plane has no cut edge, and its
  // edges are skipped.
  static constexpr double kEdgeStretch = 3.5, kEdgeSlack = 0.01;
  static constexpr int kPlanes = 14;  // measuring planes: 13 girths and the hip calipers

 private:
  // A measuring plane's triangles: those of the allowed charts with a corner
  // within the band of the plane on the rest mesh.
  struct Band {
    std::vector<int> triangles;
    std::vector<int> vertices;               // the triangles' corners, each once, in rest order along the plane
    std::vector<std::pair<int, int>> edges;  // their edges, each once, as indices into `vertices`, grouped by first corner:
    std::vector<int> first_edge;             // corner k's edges are [first_edge[k], first_edge[k + 1])
    std::vector<int> far_corner;             // per edge: its corner other than the one it is listed under
    std::vector<double> reach;               // corner k's edges can be cut only when it is this close to the plane
  };
  struct Plane {
    Eigen::Vector3d point, normal;
    double min_z = -1e300;  // the section keeps only points at or above this height
  };
  // The band of `triangles` (indices into the mesh) with its corners and
  // edges, ordered along `rest_plane` (the plane's place on the rest mesh).
  Band MakeBand(std::vector<int> triangles, const Plane& rest_plane) const;
  // Where `plane` cuts the band's edges, in 3D (`distance` is scratch).
  static void CutBand(const Band& band, const std::vector<Eigen::Vector3d>& v, const Plane& plane, std::vector<double>* distance,
                      std::vector<Eigen::Vector3d>* points);
  // The planes of the girth-like measurements, from landmarks and joints.
  std::array<Plane, kPlanes> Planes(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints) const;
  double PathLength(const std::vector<int>& chain, const std::vector<Eigen::Vector3d>& v, std::vector<Eigen::Vector3d>* points) const;

  const BodyModel& model_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<Band> bands_;                 // by plane index
  std::vector<int> sole_;                   // vertices that can be the lowest
  std::vector<int> landmarks_;              // by the Landmark enum in the .cc
  std::vector<std::vector<int>> chains_;    // skin paths, by the Chain enum in the .cc
  std::vector<int> joints_;                 // skeleton joint ids used
  double calf_level_ = 0.5, ankle_level_ = 0.2;  // between malleolus and knee, found at rest
  std::vector<int> required_;
};

// Poses `evaluator` (of the measurer's model) at rest with `shape`'s α and β
// (its pose is ignored) and measures it.
MeasurementVector MeasureShape(const BodyMeasurer& measurer, BodyEvaluator* evaluator, const BodyParameters& shape,
                               std::array<MeasurementGeometry, kNumMeasurements>* geometry = nullptr);

}  // namespace d3p
