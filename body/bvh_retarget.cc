#include "body/bvh_retarget.h"

#include <cmath>

#include "core/error.h"
#include "core/rigid3.h"

namespace d3p {
namespace {

// BVH (x, y up, z) → d3p world (x, y, z up): a cyclic permutation, no mirroring.
Eigen::Vector3d FromBvh(const Eigen::Vector3d& p) { return Eigen::Vector3d(p.z(), p.x(), p.y()); }

BvhJointMap Sided(const std::map<std::string, std::pair<std::string, std::string>>& both,
                  BvhJointMap centre) {
  for (const auto& [d3p, names] : both) {
    centre["left_" + d3p] = names.first;
    centre["right_" + d3p] = names.second;
  }
  return centre;
}

}  // namespace

BvhJointMap CmuCgspeedJointMap() {
  return Sided({{"clavicle", {"LeftShoulder", "RightShoulder"}},
                {"shoulder", {"LeftArm", "RightArm"}},
                {"elbow", {"LeftForeArm", "RightForeArm"}},
                {"wrist", {"LeftHand", "RightHand"}},
                {"hand_end", {"LeftHandIndex1", "RightHandIndex1"}},
                {"hip", {"LeftUpLeg", "RightUpLeg"}},
                {"knee", {"LeftLeg", "RightLeg"}},
                {"ankle", {"LeftFoot", "RightFoot"}},
                {"toe", {"LeftToeBase", "RightToeBase"}}},
               {{"pelvis", "Hips"},
                {"spine_lower", "Spine"},
                {"spine_upper", "Spine1"},
                {"neck", "Neck1"},
                {"head_top", "Head_end"}});
}

BvhJointMap CcBaseJointMap() {
  return Sided(
      {{"clavicle", {"CC_Base_L_Clavicle", "CC_Base_R_Clavicle"}},
       {"shoulder", {"CC_Base_L_Upperarm", "CC_Base_R_Upperarm"}},
       {"elbow", {"CC_Base_L_Forearm", "CC_Base_R_Forearm"}},
       {"wrist", {"CC_Base_L_Hand", "CC_Base_R_Hand"}},
       {"hand_end", {"CC_Base_L_Mid1", "CC_Base_R_Mid1"}},
       {"hip", {"CC_Base_L_Thigh", "CC_Base_R_Thigh"}},
       {"knee", {"CC_Base_L_Calf", "CC_Base_R_Calf"}},
       {"ankle", {"CC_Base_L_Foot", "CC_Base_R_Foot"}},
       {"toe", {"CC_Base_L_ToeBase", "CC_Base_R_ToeBase"}}},
      {{"pelvis", "CC_Base_Hip"},
       {"spine_lower", "CC_Base_Spine01"},
       {"spine_upper", "CC_Base_Spine02"},
       {"neck",
        "CC_Base_NeckTwist01"}});  // CC_Base_Head has no end site: the head follows the neck
}

std::optional<BvhJointMap> JointMapForSkeleton(const BvhMotion& motion) {
  if (motion.FindJoint("Hips") >= 0) return CmuCgspeedJointMap();
  if (motion.FindJoint("CC_Base_Hip") >= 0) return CcBaseJointMap();
  return std::nullopt;
}

bool BvhRetargetOptions::Check(std::string* why) const {
  if (first_frame < 0 || frame_step < 1 || max_frames < -1) {
    if (why) *why = "need first_frame >= 0, frame_step >= 1, max_frames >= -1";
    return false;
  }
  return fit.Check(why);
}

RetargetedMotion RetargetBvh(const BvhMotion& motion, const BvhJointMap& joint_map,
                             const Skeleton& skeleton, const SkeletonRest& rest,
                             const BvhRetargetOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  if (options.first_frame >= motion.num_frames()) {
    ThrowInputError("BVH", "first_frame",
                    "beyond the clip's " + std::to_string(motion.num_frames()) + " frames",
                    std::to_string(options.first_frame));
  }
  const int n = skeleton.num_joints();
  std::vector<int> bvh_joint(n, -1);
  for (int j = 0; j < n; ++j) {
    const auto it = joint_map.find(skeleton.joint(j).name);
    if (it == joint_map.end()) continue;
    bvh_joint[j] = motion.FindJoint(it->second);
    if (bvh_joint[j] < 0)
      ThrowInputError("BVH", it->second, "joint not in the file (mapped to " + it->first + ")");
  }
  for (const char* needed : {"pelvis", "left_hip", "right_hip", "left_ankle", "spine_upper"}) {
    if (bvh_joint[skeleton.FindJoint(needed)] < 0)
      ThrowInputError("joint map", needed, "must be mapped");
  }
  const int pelvis = skeleton.FindJoint("pelvis");
  RetargetedMotion out;
  out.frame_time = motion.frame_time * options.frame_step;
  std::vector<Eigen::Isometry3d> world;
  auto bvh_position = [&](int j) { return FromBvh(world[bvh_joint[j]].translation()); };

  // Scale from the left leg's length (hip → knee → ankle) in the first frame.
  motion.ForwardKinematics(options.first_frame, &world);
  const int hip = skeleton.FindJoint("left_hip"), knee = skeleton.FindJoint("left_knee"),
            ankle = skeleton.FindJoint("left_ankle");
  const double bvh_leg = (bvh_position(hip) - bvh_position(knee)).norm() +
                         (bvh_position(knee) - bvh_position(ankle)).norm();
  const double our_leg = (rest.joint_positions[hip] - rest.joint_positions[knee]).norm() +
                         (rest.joint_positions[knee] - rest.joint_positions[ankle]).norm();
  if (!(bvh_leg > 0)) ThrowInputError("BVH", "left leg", "has zero length");
  out.scale = our_leg / bvh_leg;

  SkeletonKinematics kinematics(skeleton, rest);
  std::vector<Eigen::Vector3d> targets(n, Eigen::Vector3d::Zero());
  std::vector<double> weights(n, 0.0);
  PoseVector pose = PoseVector::Zero();
  bool first = true;
  // Fits start from the previous frame's pose, so frames far apart in time
  // could land in another local minimum: the fit tracks the clip at up to
  // 30 frames per second and keeps every frame_step-th frame.
  const int track_limit = std::max(1, static_cast<int>(std::floor(1.0 / (30 * motion.frame_time))));
  int track = 1;
  for (int t = std::min(track_limit, options.frame_step); t >= 1; --t) {
    if (options.frame_step % t == 0) {
      track = t;
      break;
    }
  }
  for (int f = options.first_frame; f < motion.num_frames(); f += track) {
    if (options.max_frames >= 0 && static_cast<int>(out.frames.size()) >= options.max_frames) break;
    motion.ForwardKinematics(f, &world);
    // Direction targets along our bone lengths, from the pelvis outwards. A
    // mapped joint is placed from its nearest placed ancestor (skipping joints
    // that are unmapped or sit on their ancestor in the BVH, like CMU's
    // LeftShoulder on Spine1), at d3p's rest distance, along the BVH direction.
    std::fill(weights.begin(), weights.end(), 0.0);
    targets[pelvis] = bvh_position(pelvis) * out.scale;
    weights[pelvis] = 1;
    for (int j = 0; j < n; ++j) {
      const int parent = skeleton.joint(j).parent;
      if (parent < 0) continue;
      int anchor = parent;
      while (anchor >= 0 && weights[anchor] == 0) anchor = skeleton.joint(anchor).parent;
      if (bvh_joint[j] >= 0 && anchor >= 0) {
        const Eigen::Vector3d d = bvh_position(j) - bvh_position(anchor);
        const double length = (rest.joint_positions[j] - rest.joint_positions[anchor]).norm();
        if (d.norm() > 1e-9 && length > 1e-9) {
          targets[j] = targets[anchor] + length * d.normalized();
          weights[j] = 1;
          continue;
        }
      }
      // Unmapped or coincident: a placeholder without weight.
      targets[j] = targets[parent] + (rest.joint_positions[j] - rest.joint_positions[parent]);
    }
    if (first) {
      // Root orientation from the hips (left) and the spine (up).
      const Eigen::Vector3d left = (bvh_position(skeleton.FindJoint("left_hip")) -
                                    bvh_position(skeleton.FindJoint("right_hip")))
                                       .normalized();
      Eigen::Vector3d up = bvh_position(skeleton.FindJoint("spine_upper")) - bvh_position(pelvis);
      up = (up - up.dot(left) * left).normalized();
      Eigen::Matrix3d world_from_body;
      world_from_body << left.cross(up), left, up;
      pose.segment<3>(3) = RotationMatrixToAngleAxis(world_from_body);
      pose.head<3>() = targets[pelvis] - rest.joint_positions[pelvis];
      first = false;
    }
    const SkeletonFitSummary summary = FitPoseToJointPositions(
        &kinematics, targets, weights, BoneScaleVector::Zero(), &pose, options.fit);
    if (!std::isfinite(summary.rms_error_m) || !pose.allFinite()) {
      ThrowInputError(
          "BVH", "frame " + std::to_string(f),
          "the skeleton could not be fitted to this frame's joints (values too large?)");
    }
    if ((f - options.first_frame) % options.frame_step != 0) continue;
    out.frames.push_back(f);
    out.poses.push_back(pose);
    out.rms_error_m.push_back(summary.rms_error_m);
  }
  return out;
}

}  // namespace d3p
