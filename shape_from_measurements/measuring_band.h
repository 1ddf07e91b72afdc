#pragma once

// The measurements' plane sections, fast: a measuring band is the mesh cells
// near a measuring plane at rest (its quads, cut as their two triangles
// across the q0–q2 diagonal, and its other triangles), with their adjacency,
// so that a section is followed along its curves from cell to cell instead
// of testing every triangle. Internal to shape_from_measurements/ (the
// BodyMeasurer uses it); points are interpolated with EdgeCut
// (body/section_geometry.h) as every section in d3p is.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace d3p {

// A measuring plane's cells: the model's quads (its triangle fans, whose
// centre vertices the sections pass by: a quad is cut as its two
// triangles across the q0–q2 diagonal, with a point only where the plane
// crosses a quad edge) and its other triangles, with their adjacency, so a
// section is followed along its curves from cell to cell.
struct MeasuringBand {
  // Cells and corners are numbered in a space-filling order of their rest
  // positions, so following a curve reads memory in runs. Slot s of a cell
  // is its edge from corners[s] to corners[(s + 1) mod 4].
  // 16-bit numbers (a band has fewer corners and cells than that): 24 bytes a cell.
  static constexpr std::uint16_t kNone = 0xffff;
  struct Cell {
    std::uint16_t
        corners[4];          // indices into `vertices`; a triangle repeats corners[0] as corners[3]
    std::uint16_t next[4];   // the band cell across each slot (kNone: none)
    unsigned char entry[4];  // that cell's slot for the same edge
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
struct MeasuringPlane {
  Eigen::Vector3d point, normal;
  double min_z = -1e300;  // the section keeps only points at or above this height
};
// A section: its points in order along its curves; curve c is
// points[curve_start[c], curve_start[c + 1]).
struct BandSection {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> curve_start;
  std::vector<unsigned char> closed;  // per curve
};

// The band of `band_cells` (indices into `mesh_cells`: quads, a triangle
// repeating corner 0 as corner 3) with its corners, edges and adjacency at
// the `rest` positions; its forest follows the plane with normal `across`.
MeasuringBand MakeMeasuringBand(const std::vector<std::array<int, 4>>& mesh_cells,
                                const std::vector<Eigen::Vector3d>& rest,
                                const std::vector<int>& band_cells, const Eigen::Vector3d& across);

// Where `plane` cuts the band's edges at positions `v`, curve by curve;
// false when a rim corner changed side (the section may reach past the band).
bool CutBand(const MeasuringBand& band, const std::vector<Eigen::Vector3d>& v,
             const MeasuringPlane& plane, BandSection* section);

// The closed curves of `section` that go round the plane's point, as a tape
// round the neck does; false (and `around` unset) when none does.
bool CurvesAroundThePoint(const BandSection& section, const MeasuringPlane& plane,
                          const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                          BandSection* around);

// The section's convex hull in the plane's basis (e1, e2), counter-clockwise.
void SectionHull(const BandSection& section, const MeasuringPlane& plane, const Eigen::Vector3d& e1,
                 const Eigen::Vector3d& e2, std::vector<Eigen::Vector2d>* hull);

}  // namespace d3p
