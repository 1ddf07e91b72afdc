#pragma once

// Fits the pose θ of the 45-DOF skeleton to target joint positions:
// min_θ Σ_j w_j |p_j(θ, α) − t_j|² + ε |θ − θ₀|², θ inside the joint limits,
// by Levenberg-Marquardt on the analytic joint Jacobians with the step
// projected onto the limits. Used to retarget motion capture and to start the
// pose solver from triangulated joints. ε keeps angles that the positions do
// not determine (a straight limb's twist) where they started.

#include <string>
#include <vector>

#include "body/skeleton.h"
#include "core/termination.h"

namespace d3p {

struct SkeletonFitOptions {
  int max_iterations = 100;
  double function_tolerance =
      1e-9;                       // stop when a step lowers the cost by less than this (relative)
  double initial_damping = 1e-3;  // λ, relative to the normal matrix' diagonal
  double prior_weight = 1e-6;     // ε, per radian² (m² units of the cost)
  bool respect_limits =
      true;  // false: joint angles may leave their limits (e.g. to change the rest pose)
  bool fix_root = false;  // keep the root translation and rotation as given

  bool Check(std::string* why) const;
};

struct SkeletonFitSummary {
  int iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  double rms_error_m = 0;  // RMS distance of the weighted joints to their targets
  Termination termination = Termination::kNoConvergence;
  std::string message;

  bool IsSolutionUsable() const { return IsUsable(termination); }
  std::string BriefReport() const;
};

// `targets` and `weights` have one entry per skeleton joint (weight 0 ignores
// a joint). `pose` is the start and receives the result; `bone_scales` stay fixed.
SkeletonFitSummary FitPoseToJointPositions(SkeletonKinematics* kinematics,
                                           const std::vector<Eigen::Vector3d>& targets,
                                           const std::vector<double>& weights,
                                           const BoneScaleVector& bone_scales, PoseVector* pose,
                                           const SkeletonFitOptions& options = {});

}  // namespace d3p
