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
// once (landmark vertices, the mesh cells near each measuring plane, skin
// paths as vertex chains), so measuring a shape reads only a few thousand
// vertices (required_vertices()).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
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
  // A plane first cuts only the cells within about 1.5 cm of it at rest
  // (times `band_scale`; 1.2–6.5 cm by plane, the widest after a 2 cm band
  // inside them), and all the cells of its charts when the band's rim
  // changes side, so the values do not depend on the bands (tests hold
  // this over shapes from the fit's ±4σ box).
  explicit BodyMeasurer(const BodyModel& model, double band_scale = 1.0);

  // All 44 of a rest-pose body: `vertices` and `joints` (skeleton joint
  // positions) as BodyEvaluator gives them for θ = 0; only
  // required_vertices() of `vertices` are read.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3d>& joints) const;
  // The same, with each measurement's geometry.
  MeasurementVector Measure(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3d>& joints,
                            std::array<MeasurementGeometry, kNumMeasurements>* geometry) const;

  // The same from vertices of which only required_vertices() are current
  // (as the fit poses them): false, and `m` unset, when a section may leave
  // its band (a shape far outside the population); Measure() then needs
  // all the vertices.
  bool MeasureFromRequired(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3d>& joints,
                           MeasurementVector* m) const;

  const std::vector<int>& required_vertices() const { return required_; }

  static constexpr int kPlanes = 14;  // measuring planes: 13 girths and the hip calipers

 private:
  // A measuring plane's cells: the model's quads (its triangle fans, whose
  // centre vertices the sections pass by: a quad is cut as its two
  // triangles across the q0–q2 diagonal, with a point only where the plane
  // crosses a quad edge) and its other triangles, with their adjacency, so a
  // section is followed along its curves from cell to cell.
  struct Band {
    // Cells and corners are numbered in a space-filling order of their rest
    // positions, so following a curve reads memory in runs. Slot s of a cell
    // is its edge from corners[s] to corners[(s + 1) mod 4].
    // 16-bit numbers (a band has fewer corners and cells than that): 24 bytes a cell.
    static constexpr std::uint16_t kNone = 0xffff;
    struct Cell {
      std::uint16_t corners[4];  // indices into `vertices`; a triangle repeats corners[0] as corners[3]
      std::uint16_t next[4];     // the band cell across each slot (kNone: none)
      unsigned char entry[4];   // that cell's slot for the same edge
      // Bit s: slot s's cut point is interpolated from corners[s + 1], as the
      // mesh's lowest-numbered cell on the edge runs it (which fixes its rounding).
      unsigned char reversed;
    };
    // An edge where a curve may be found: its corners (as interpolated) and a cell on it.
    struct Seed {
      int a, b, cell, slot;
    };
    std::vector<int> vertices;  // the cells' corners (mesh vertices), each once
    std::vector<Cell> cells;
    // Where a curve may be found: a spanning tree of each component of the
    // corners (every closed curve separates the band, so crosses one of its
    // edges), each corner's edge to its parent (parent[k] == k: a root),
    // and the band's boundary edges (every open curve ends on two) but those
    // the rim check covers.
    std::vector<int> parent;
    std::vector<Seed> corner_seeds;  // per corner, its edge to its parent
    std::vector<Seed> seeds;
    // Per corner: 0, or 1 | 2·(below the plane at rest) for a corner on the
    // band's side (of cells the plane's charts allow but the band leaves
    // out): while none changes side the section stays inside the band.
    std::vector<unsigned char> rim_side;
  };
  struct Plane {
    Eigen::Vector3d point, normal;
    double min_z = -1e300;  // the section keeps only points at or above this height
  };
  // A section: its points in order along its curves; curve c is
  // points[curve_start[c], curve_start[c + 1]).
  struct Section {
    std::vector<Eigen::Vector3d> points;
    std::vector<int> curve_start;
    std::vector<unsigned char> closed;  // per curve
  };
  // The band of `cells` (indices into cells_) with its corners, edges and
  // adjacency; its forest follows the plane with normal `across`.
  Band MakeBand(const std::vector<int>& cells, const Eigen::Vector3d& across) const;
  // Where `plane` cuts the band's edges, curve by curve; false when a rim
  // corner changed side (the section may reach past the band).
  static bool CutBand(const Band& band, const std::vector<Eigen::Vector3d>& v, const Plane& plane, Section* section);
  // The cells of plane `p`'s charts (and near its point, for the neck and wrist planes).
  std::vector<int> ChartCells(int p) const;
  // Plane p's section from all the cells of its charts, built at first use.
  const Band& WholeChartBand(int p) const;
  MeasurementVector MeasureWith(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints,
                                std::array<MeasurementGeometry, kNumMeasurements>* geometry, bool required_only, bool* complete) const;
  // The closed curves of `section` that go round the plane's point, as a
  // tape round the neck does; false (and `around` unset) when none does.
  static bool CurvesAroundThePoint(const Section& section, const Plane& plane, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                   Section* around);
  // The section's convex hull in the plane's basis (e1, e2), counter-clockwise.
  static void SectionHull(const Section& section, const Plane& plane, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                          std::vector<Eigen::Vector2d>* hull);
  // The planes of the girth-like measurements, from landmarks and joints.
  std::array<Plane, kPlanes> Planes(const std::vector<Eigen::Vector3d>& v, const std::vector<Eigen::Vector3d>& joints) const;
  double PathLength(const std::vector<int>& chain, const std::vector<Eigen::Vector3d>& v, std::vector<Eigen::Vector3d>* points) const;

  const BodyModel& model_;
  std::vector<std::array<int, 4>> cells_;  // the mesh's quads and other triangles (corner 0 repeated), in the order of their first triangle
  std::vector<int> cell_chart_;
  std::vector<Band> bands_;                 // by plane index
  std::vector<Band> inner_bands_;           // narrower, tried first (none where the band is narrow already)
  std::array<Plane, kPlanes> rest_planes_;
  struct WholeChartBands;                   // shared by copies, filled at first use (thread-safe)
  std::shared_ptr<WholeChartBands> whole_;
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
