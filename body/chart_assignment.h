#pragma once

// DensePose charts for a skinned body mesh.
//
// Each triangle gets the body part its skinning weights favour
// (torso, head, upper/lower arm, hand, upper/lower leg, foot), split into the
// 24 DensePose charts by side (the subject's left is +y) and by front/back:
// limbs by which side of their bone axis the triangle lies (x), the torso by
// which side of its cross-section's centre, the head into right/left halves.
// The left side is labelled and the right mirrors it, so the labelling is
// exactly symmetric on a symmetric mesh; islands are merged into neighbours so
// that every chart is one connected piece.

#include <cstdint>
#include <vector>

#include "body/mesh_topology.h"
#include "body/skinning.h"

namespace d3p {

std::vector<std::uint8_t> AssignCharts(const Skeleton& skeleton, const SkeletonRest& rest,
                                       const SkinnedMesh& mesh, const Triangles& triangles,
                                       const std::vector<int>& triangle_mirror);

}  // namespace d3p
