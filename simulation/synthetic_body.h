#pragma once

// A synthetic skinned body for tests and benchmarks: points on capsules
// around every bone of a skeleton's rest pose, blended between a bone's joint
// and its neighbours near the joints (up to three influences), with a random
// sparse shape basis. Deterministic for a seed.

#include "body/skinning.h"

namespace d3p::simulation {

SkinnedMesh CapsuleBody(const Skeleton& skeleton, const SkeletonRest& rest, int points_per_bone,
                        unsigned seed);

}  // namespace d3p::simulation
