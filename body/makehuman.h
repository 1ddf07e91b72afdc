#pragma once

// Readers for the MakeHuman 1.x CC0 assets (../shared/data/makehuman): the
// base mesh (OBJ with per-corner UVs and face groups), shape targets
// (.target: sparse vertex offsets), the default skeleton (.mhskel) and its
// skinning weights (.mhw). MakeHuman meshes are in decimetres, y up, facing +z;
// these readers keep the file's numbers and frame, conversion is the caller's.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

// A triangle/quad mesh as an OBJ file holds it (indices 0-based).
struct PolygonMesh {
  struct Face {
    std::array<int, 4> positions{-1, -1, -1, -1};
    std::array<int, 4> texcoords{-1, -1, -1, -1};  // −1 where the file gives none
    int num_corners = 0;                           // 3 or 4
    int group = -1;                                // index into groups, −1 before any 'g'
  };
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Vector2d> texcoords;
  std::vector<Face> faces;
  std::vector<std::string> groups;

  int FindGroup(std::string_view name) const;  // −1 when absent
};

// Reads v, vt, f (v, v/vt, v/vt/vn, v//vn; negative indices relative), g;
// ignores vn, s, o, usemtl, mtllib and comments. Throws d3p::Error naming the
// line on malformed numbers, out-of-range indices or faces of other than 3-4 corners.
PolygonMesh ParseObj(std::string_view text, std::string_view source);
PolygonMesh ReadObj(const std::filesystem::path& path);

// A .target: one "index dx dy dz" per moved vertex. Indices must be < num_vertices.
struct VertexOffset {
  int vertex = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
std::vector<VertexOffset> ParseMakeHumanTarget(std::string_view text, std::string_view source,
                                               int num_vertices);

struct MakeHumanRig {
  struct Bone {
    std::string name;
    int parent = -1;         // index into bones
    std::string head, tail;  // joint names
  };
  std::vector<Bone> bones;                         // parents before children
  std::map<std::string, std::vector<int>> joints;  // joint → vertices whose mean is its position

  int FindBone(std::string_view name) const;
  // Mean of the joint's vertices.
  Eigen::Vector3d JointPosition(const std::string& joint,
                                const std::vector<Eigen::Vector3d>& positions) const;
};
MakeHumanRig ParseMakeHumanSkeleton(std::string_view text, std::string_view source,
                                    int num_vertices);

// bone name → (vertex, weight) list.
using MakeHumanWeights = std::map<std::string, std::vector<std::pair<int, double>>>;
MakeHumanWeights ParseMakeHumanWeights(std::string_view text, std::string_view source,
                                       int num_vertices);

}  // namespace d3p
