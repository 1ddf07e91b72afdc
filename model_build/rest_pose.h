#pragma once

// Changing a skinned body's rest pose. MakeHuman's mesh stands with its arms
// about 50° down, elbows bent and feet apart; d3p's rest is the measurement
// A-pose: arms straight and 45° below horizontal in the frontal plane, legs
// straight and vertical with the feet under the hips (hip-width apart).
//
// The change is made with free joint rotations, not the 45 DOF: a hinge axis
// derived from a bent MakeHuman limb cannot straighten it exactly. Each
// listed joint's segment (the bone to its child) is turned by the shortest
// rotation onto its target direction; the others keep their rest relative to
// their parent. The skin follows by linear blend skinning.

#include <map>
#include <string>

#include "body/skinning.h"

namespace d3p {

struct RebasedBody {
  SkinnedMesh mesh;
  SkeletonRest rest;
};

// Joint name → world direction of its segment in the measurement A-pose
// (arms: shoulder, elbow, forearm twist, wrist; legs: hip, knee).
std::map<std::string, Eigen::Vector3d> MeasurementAPoseDirections();

// Throws d3p::Error when a named joint is unknown or has no child segment.
RebasedBody RebaseRestPose(const Skeleton& skeleton, const SkeletonRest& rest,
                           const SkinnedMesh& mesh,
                           const std::map<std::string, Eigen::Vector3d>& segment_directions);

}  // namespace d3p
