#pragma once

// Checks and maps on triangle meshes: manifoldness and closedness (through
// OpenMesh's half-edge structure, which refuses non-manifold faces), face
// adjacency, mirror maps of left/right-symmetric meshes, and a search for
// self-intersections between non-adjacent triangles.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace d3p {

using Triangles = std::vector<std::array<int, 3>>;

struct MeshTopologySummary {
  int vertices = 0, triangles = 0, edges = 0;
  int unused_vertices = 0;
  int rejected_faces =
      0;  // faces OpenMesh refused: non-manifold edge or vertex, or flipped orientation
  int boundary_edges = 0;
  int components = 0;
  int euler_characteristic = 0;  // V − E + F
  bool closed() const { return boundary_edges == 0; }
  bool manifold() const { return rejected_faces == 0 && unused_vertices == 0; }
  // Genus of a closed, connected, manifold mesh: (2 − χ) / 2.
  int genus() const { return (2 - euler_characteristic) / 2; }
  std::string BriefReport() const;
};
MeshTopologySummary AnalyzeTopology(int num_vertices, const Triangles& triangles);

// The undirected edge a–b as one number (the same for b–a), for hashing.
std::uint64_t EdgeKey(int a, int b);

// Unit area-weighted vertex normals of `vertices` (outward for
// counter-clockwise triangles); zero for a vertex in no triangle.
std::vector<Eigen::Vector3d> VertexNormals(const std::vector<Eigen::Vector3d>& vertices,
                                           const Triangles& triangles);

// For each triangle, the three triangles across its edges (k: edge k → k+1), −1 on a boundary.
std::vector<std::array<int, 3>> TriangleNeighbours(int num_vertices, const Triangles& triangles);

// mirror[i]: the vertex at vertex i's position mirrored in y = 0 (within
// `tolerance`), −1 where there is none.
std::vector<int> MirrorVertexMap(const std::vector<Eigen::Vector3d>& vertices, double tolerance);
// mirror[t]: the triangle whose vertices mirror t's, −1 where there is none.
std::vector<int> MirrorTriangleMap(const Triangles& triangles,
                                   const std::vector<int>& vertex_mirror);

// Pairs of triangles sharing no vertex that intersect (up to `max_pairs`).
std::vector<std::pair<int, int>> FindSelfIntersections(const std::vector<Eigen::Vector3d>& vertices,
                                                       const Triangles& triangles,
                                                       size_t max_pairs = 100);

// Quads stored as fans (the default model's subdivision): four consecutive
// triangles (q0, q1, c), (q1, q2, c), (q2, q3, c), (q3, q0, c) round a centre
// vertex c that no other triangle uses; with `labels` (one per triangle, such
// as its chart), only fans whose four triangles share a label. fan[t] is the
// quad of triangle t, −1 for a triangle of no fan.
struct QuadFans {
  std::vector<std::array<int, 4>> quads;  // corners q0..q3
  std::vector<int> first_triangle;        // per quad, the fan's first triangle
  std::vector<int> fan;                   // per triangle
};
QuadFans FindQuadFans(int num_vertices, const Triangles& triangles,
                      const std::vector<std::uint8_t>& labels = {});

// Each vertex's 1-ring: the other corners of its triangles, sorted, once each.
std::vector<std::vector<int>> VertexRings(int num_vertices, const Triangles& triangles);

// `region` (any order, repeats allowed) and `rings` rings of VertexRings
// round it, sorted, once each.
void GrowRegion(const std::vector<std::vector<int>>& ring, int rings, std::vector<int>* region);

// Removes self-intersections by local smoothing: the vertices of intersecting
// triangles and their rings are moved toward their neighbours' mean (uniform
// Laplacian, λ = 0.5, three steps), then the search is repeated, up to
// `max_rounds` times. Returns the pairs that remain (empty on success).
std::vector<std::pair<int, int>> RelaxSelfIntersections(std::vector<Eigen::Vector3d>* vertices,
                                                        const Triangles& triangles,
                                                        int max_rounds = 20);

// Rounds creases: two triangles that `eligible` marks meeting at a
// dihedral angle (between their normals) above `max_degrees` make an edge
// sharp; the vertices of both, grown by rings, are its region, over which a
// field (the vertices themselves, or a displacement of them) is relaxed
// toward its neighbours' mean (uniform Laplacian, λ = 0.5).
class CreaseRelaxer {
 public:
  CreaseRelaxer(int num_vertices, const Triangles& triangles, std::vector<bool> eligible,
                double max_degrees);
  int CountSharp(const std::vector<Eigen::Vector3d>& vertices) const;
  // The sharp edges' vertices and `rings` rings round them, added to `region`
  // (sorted, once each); false when no edge is sharp.
  bool AddSharpRegion(const std::vector<Eigen::Vector3d>& vertices, int rings,
                      std::vector<int>* region) const;
  void Relax(std::vector<Eigen::Vector3d>* field, const std::vector<int>& region, int steps) const;
  // Relaxes the vertices where they crease, three steps a round, the region
  // a ring wider every four rounds (a crease pinched between two surfaces,
  // an armpit, needs room to open), up to `max_rounds` rounds. Returns the
  // number of sharp edges that remain.
  int RelaxVertices(std::vector<Eigen::Vector3d>* vertices, int max_rounds = 40) const;

 private:
  // The sharp edges, as the pairs of triangles that meet there.
  std::vector<std::array<int, 2>> SharpEdges(const std::vector<Eigen::Vector3d>& vertices) const;

  const Triangles& triangles_;
  std::vector<bool> eligible_;
  double min_cos_;
  std::vector<std::vector<int>> ring_;
  std::vector<std::array<int, 3>> neighbours_;
};

}  // namespace d3p
