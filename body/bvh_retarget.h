#pragma once

// Retargets BVH motion capture onto d3p's 45-DOF skeleton: each frame's bone
// directions are taken from the BVH (joint positions by forward kinematics,
// mapped joint to joint), laid along d3p's own bone lengths from the pelvis
// out, and the pose is fitted to those targets (FitPoseToJointPositions),
// each frame starting from the previous one. The first frame's root
// orientation comes from the hips and spine. Units and the up axis are
// converted: BVH files are y up; scale comes from the leg length ratio.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "body/bvh.h"
#include "body/skeleton_fit.h"

namespace d3p {

// d3p joint name → BVH joint name. Joints left out get no target.
using BvhJointMap = std::map<std::string, std::string>;

// The cgspeed "MotionBuilder-friendly" CMU skeleton (Hips, LeftUpLeg, ...).
BvhJointMap CmuCgspeedJointMap();
// Reallusion's CC_Base skeleton of the iClone CMU conversions (CC_Base_Hip, ...).
BvhJointMap CcBaseJointMap();
// The map for the clip's skeleton, told by its root joint (Hips: cgspeed,
// CC_Base_Hip: CC_Base); nullopt for any other skeleton.
std::optional<BvhJointMap> JointMapForSkeleton(const BvhMotion& motion);

struct BvhRetargetOptions {
  int first_frame = 0;
  int frame_step =
      1;  // keep every n-th frame (the fit still tracks the frames between at ≥ 30 fps)
  int max_frames = -1;  // −1: to the end
  SkeletonFitOptions fit;

  bool Check(std::string* why) const;
};

struct RetargetedMotion {
  std::vector<int> frames;  // BVH frame indices
  std::vector<PoseVector> poses;
  std::vector<double> rms_error_m;  // per frame: joints vs their direction targets
  double frame_time = 0;            // seconds between retargeted frames
  double scale = 0;                 // metres per BVH unit
};

// Throws d3p::Error naming the BVH joint when a mapped joint is missing.
RetargetedMotion RetargetBvh(const BvhMotion& motion, const BvhJointMap& joint_map,
                             const Skeleton& skeleton, const SkeletonRest& rest,
                             const BvhRetargetOptions& options = {});

}  // namespace d3p
