#pragma once

// Evaluates a BodyModel: posed vertices, skeleton joints, the 18 keypoints
// and the 17 limb directions, with analytic Jacobians with respect to θ, α
// and β. All buffers are allocated in the constructor; evaluation and the
// Jacobians allocate nothing. Not thread-safe: use one evaluator per thread.

#include <Eigen/Core>
#include <array>

#include "body/body_model.h"
#include "body/skinning.h"

namespace d3p {

// The body's parameters: pose θ, bone scales α, shape offsets β.
struct BodyParameters {
  PoseVector pose = PoseVector::Zero();
  BoneScaleVector alpha = BoneScaleVector::Zero();
  ShapeOffsetVector beta = ShapeOffsetVector::Zero();
};

using PoseJacobian = Eigen::Matrix<double, 3, kNumPoseDofs>;
using AlphaJacobian = Eigen::Matrix<double, 3, kNumBoneScales>;
using BetaJacobian = Eigen::Matrix<double, 3, kNumShapeOffsets>;

class BodyEvaluator {
 public:
  // Copies what it needs from `model` (which may then go away).
  explicit BodyEvaluator(const BodyModel& model);

  // Everything: skeleton, keypoints, limbs and all vertices.
  void Evaluate(const BodyParameters& parameters);
  // Skeleton, keypoints and limbs only; Vertex() works for any vertex, vertices() is stale.
  void EvaluateKeypoints(const BodyParameters& parameters);

  const std::vector<Eigen::Vector3d>& vertices() const { return skinning_.vertices(); }
  Eigen::Vector3d Vertex(int vertex) const { return skinning_.Vertex(vertex); }
  Eigen::Vector3d Joint(int joint) const { return skinning_.kinematics().JointPosition(joint); }
  const std::array<Eigen::Vector3d, kNumKeypoints>& keypoints() const { return keypoints_; }
  // Unit direction of each limb (zero where its keypoints coincide).
  const std::array<Eigen::Vector3d, kNumLimbs>& limb_directions() const { return limbs_; }
  const SkeletonKinematics& kinematics() const { return skinning_.kinematics(); }

  // Jacobians at the last evaluation; any output may be null. Joints do not
  // depend on β.
  void JointJacobians(int joint, PoseJacobian* d_pose, AlphaJacobian* d_alpha) const;
  void VertexJacobians(int vertex, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                       BetaJacobian* d_beta) const;
  void KeypointJacobians(int keypoint, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                         BetaJacobian* d_beta) const;
  // Σ_c weights[c] · vertex c (up to 4 vertices, e.g. a face's corners) at
  // the last evaluation, and on request its d/dθ.
  Eigen::Vector3d BlendedPoint(const int* vertices, const double* weights, int count,
                               PoseJacobian* d_pose) const {
    return skinning_.BlendedPoint(vertices, weights, count, d_pose);
  }
  // Of the unit limb direction.
  void LimbJacobians(int limb, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                     BetaJacobian* d_beta) const;

 private:
  void UpdateKeypoints();

  SkinningEvaluator skinning_;
  std::array<KeypointDefinition, kNumKeypoints> definitions_;
  std::array<Eigen::Vector3d, kNumKeypoints> keypoints_;
  std::array<Eigen::Vector3d, kNumLimbs> limbs_;
};

}  // namespace d3p
