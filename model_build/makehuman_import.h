#pragma once

// Imports the MakeHuman base mesh (hm08) as a d3p skinned body: the body
// group's vertices in d3p's body frame (metres, x forward, y left, z up, feet
// on z = 0), triangles with per-corner UVs, the rest positions of the 45-DOF
// skeleton's joints taken from MakeHuman's joints, and MakeHuman's skinning
// weights mapped onto d3p's joints, pruned to four per vertex and renormalised.
// The rest pose is MakeHuman's own (arms about 50° down, elbows slightly bent,
// feet apart), not yet d3p's measurement A-pose.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "body/makehuman.h"
#include "body/skeleton.h"
#include "body/skinning.h"

namespace d3p {

inline constexpr double kMakeHumanMetres = 0.1;  // per unit: MakeHuman meshes are in decimetres

struct ImportedBody {
  SkinnedMesh mesh;  // no shape basis yet
  SkeletonRest rest;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<Eigen::Vector2d, 3>> triangle_uvs;
  std::vector<std::array<int, 4>> quads;  // the body's faces as MakeHuman has them (all quads)
  int pruned_influences = 0;              // vertex-bone weights dropped to keep four per vertex
};

// The parsed MakeHuman files the import needs.
struct MakeHumanAssets {
  std::filesystem::path dir;
  PolygonMesh base;
  MakeHumanRig rig;
  MakeHumanWeights weights;
};
// `makehuman_dir` is the shared data's makehuman/ folder.
MakeHumanAssets LoadMakeHumanAssets(const std::filesystem::path& makehuman_dir);

// `base_offsets` (empty, or one per base-mesh vertex, in MakeHuman's units and
// frame) are added to the base mesh first: applied targets, which move the
// joints too, as in MakeHuman.
ImportedBody ImportMakeHumanBody(const MakeHumanAssets& assets, const Skeleton& skeleton,
                                 const std::vector<Eigen::Vector3d>& base_offsets = {});
ImportedBody ImportMakeHumanBody(const std::filesystem::path& makehuman_dir,
                                 const Skeleton& skeleton);

// d3p joint name for a MakeHuman bone (by the bone or its nearest listed
// ancestor), e.g. "lowerarm02.L" → "left_forearm_twist".
std::string D3pJointForMakeHumanBone(const MakeHumanRig& rig, int bone);

}  // namespace d3p
