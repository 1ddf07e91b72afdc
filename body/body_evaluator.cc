#include "body/body_evaluator.h"

namespace d3p {

BodyEvaluator::BodyEvaluator(const BodyModel& model)
    : skinning_(Skeleton::Default(), model.rest, model.mesh), definitions_(model.keypoints) {
  UpdateKeypoints();
}

void BodyEvaluator::Evaluate(const BodyParameters& p) {
  skinning_.Evaluate(p.pose, p.alpha, p.beta);
  UpdateKeypoints();
}

void BodyEvaluator::EvaluateKeypoints(const BodyParameters& p) {
  skinning_.EvaluateSkeleton(p.pose, p.alpha, p.beta);
  UpdateKeypoints();
}

void BodyEvaluator::UpdateKeypoints() {
  for (int k = 0; k < kNumKeypoints; ++k) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (const auto& [j, w] : definitions_[k].joints) x += w * Joint(j);
    for (const auto& [v, w] : definitions_[k].vertices) x += w * Vertex(v);
    keypoints_[k] = x;
  }
  for (int l = 0; l < kNumLimbs; ++l) {
    const Eigen::Vector3d d = keypoints_[LimbKeypoints()[l][1]] - keypoints_[LimbKeypoints()[l][0]];
    const double norm = d.norm();
    limbs_[l] = norm > 0 ? Eigen::Vector3d(d / norm) : Eigen::Vector3d::Zero();
  }
}

void BodyEvaluator::JointJacobians(int joint, PoseJacobian* d_pose, AlphaJacobian* d_alpha) const {
  skinning_.kinematics().JointJacobians(joint, d_pose, d_alpha);
}

void BodyEvaluator::VertexJacobians(int vertex, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                                    BetaJacobian* d_beta) const {
  skinning_.VertexJacobians(vertex, d_pose, d_alpha, d_beta);
}

void BodyEvaluator::KeypointJacobians(int keypoint, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                                      BetaJacobian* d_beta) const {
  if (d_pose) d_pose->setZero();
  if (d_alpha) d_alpha->setZero();
  if (d_beta) d_beta->setZero();
  PoseJacobian jp;
  AlphaJacobian ja;
  BetaJacobian jb;
  for (const auto& [j, w] : definitions_[keypoint].joints) {
    JointJacobians(j, d_pose ? &jp : nullptr, d_alpha ? &ja : nullptr);
    if (d_pose) *d_pose += w * jp;
    if (d_alpha) *d_alpha += w * ja;
  }
  for (const auto& [v, w] : definitions_[keypoint].vertices) {
    VertexJacobians(v, d_pose ? &jp : nullptr, d_alpha ? &ja : nullptr, d_beta ? &jb : nullptr);
    if (d_pose) *d_pose += w * jp;
    if (d_alpha) *d_alpha += w * ja;
    if (d_beta) *d_beta += w * jb;
  }
}

void BodyEvaluator::LimbJacobians(int limb, PoseJacobian* d_pose, AlphaJacobian* d_alpha,
                                  BetaJacobian* d_beta) const {
  const int a = LimbKeypoints()[limb][0], b = LimbKeypoints()[limb][1];
  const Eigen::Vector3d d = keypoints_[b] - keypoints_[a];
  const double norm = d.norm();
  // d(d/|d|) = (I − u uᵀ) / |d| · d(d).
  const Eigen::Matrix3d m =
      norm > 0 ? Eigen::Matrix3d(
                     (Eigen::Matrix3d::Identity() - limbs_[limb] * limbs_[limb].transpose()) / norm)
               : Eigen::Matrix3d::Zero();
  PoseJacobian pa, pb;
  AlphaJacobian aa, ab;
  BetaJacobian ba, bb;
  KeypointJacobians(a, d_pose ? &pa : nullptr, d_alpha ? &aa : nullptr, d_beta ? &ba : nullptr);
  KeypointJacobians(b, d_pose ? &pb : nullptr, d_alpha ? &ab : nullptr, d_beta ? &bb : nullptr);
  if (d_pose) *d_pose = m * (pb - pa);
  if (d_alpha) *d_alpha = m * (ab - aa);
  if (d_beta) *d_beta = m * (bb - ba);
}

}  // namespace d3p
