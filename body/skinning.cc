#include "body/skinning.h"

#include <cmath>

#include "core/error.h"

namespace d3p {

bool SkinnedMesh::Check(int num_joints, std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  const size_t n = rest_vertices.size();
  if (influence_joints.size() != n || influence_weights.size() != n) {
    return fail("influences for " + std::to_string(influence_joints.size()) + " vertices, mesh has " +
                std::to_string(n));
  }
  if (shape_basis.size() != 0 &&
      (shape_basis.rows() != static_cast<Eigen::Index>(3 * n) || shape_basis.cols() != kNumShapeOffsets)) {
    return fail("shape basis is " + std::to_string(shape_basis.rows()) + "x" + std::to_string(shape_basis.cols()) +
                ", expected " + std::to_string(3 * n) + "x26");
  }
  for (size_t i = 0; i < n; ++i) {
    if (!rest_vertices[i].allFinite()) return fail("vertex " + std::to_string(i) + " is not finite");
    double sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = influence_joints[i][k];
      const double w = influence_weights[i][k];
      if (!(w >= 0) || !std::isfinite(w)) return fail("vertex " + std::to_string(i) + ": weight " + FormatDouble(w));
      if (j < -1 || j >= num_joints) return fail("vertex " + std::to_string(i) + ": joint " + std::to_string(j));
      if (j == -1 && w != 0) return fail("vertex " + std::to_string(i) + ": weight on no joint");
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-6) {
      return fail("vertex " + std::to_string(i) + ": weights sum to " + FormatDouble(sum) + ", not 1");
    }
  }
  return true;
}

SkinningEvaluator::SkinningEvaluator(const Skeleton& skeleton, const SkeletonRest& rest, const SkinnedMesh& mesh)
    : kinematics_(skeleton, rest),
      joints_(mesh.influence_joints),
      weights_(mesh.influence_weights),
      shape_basis_t_(mesh.shape_basis.transpose()) {
  std::string why;
  if (!mesh.Check(skeleton.num_joints(), &why)) throw Error("skinned mesh: " + why);
  const int n = mesh.num_vertices();
  rest_vertices_ = mesh.rest_vertices;
  rest_joints_ = rest.joint_positions;
  blend_linear_.assign(skeleton.num_joints(), Eigen::Matrix3d::Identity());
  blend_offset_.assign(skeleton.num_joints(), Eigen::Vector3d::Zero());
  shape_delta_.assign(n, Eigen::Vector3d::Zero());
  posed_.assign(n, Eigen::Vector3d::Zero());
  segment_scale_.assign(skeleton.num_joints(), 1.0);
  Evaluate(PoseVector::Zero(), BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
}

Eigen::Vector3d SkinningEvaluator::LocalOffset(int vertex, int slot) const {
  return rest_vertices_[vertex] + shape_delta_[vertex] - rest_joints_[joints_[vertex][slot]];
}

void SkinningEvaluator::Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales,
                                 const ShapeOffsetVector& shape_offsets) {
  kinematics_.Evaluate(pose, bone_scales);
  shape_offsets_ = shape_offsets;
  for (int j = 0; j < kinematics_.skeleton().num_joints(); ++j) {
    segment_scale_[j] = kinematics_.SegmentScale(j);
    const Eigen::Isometry3d& frame = kinematics_.world_from_joint(j);
    blend_linear_[j] = segment_scale_[j] * frame.linear();
    blend_offset_[j] = frame.translation() - blend_linear_[j] * rest_joints_[j];
  }
  // Blend the joints' affine maps first, then apply one map per vertex.
  const int n = static_cast<int>(posed_.size());
  const bool has_shape = shape_basis_t_.size() != 0;
  for (int i = 0; i < n; ++i) {
    shape_delta_[i] = has_shape ? Eigen::Vector3d(shape_basis_t_.middleCols<3>(3 * i).transpose() * shape_offsets)
                                : Eigen::Vector3d::Zero();
    Eigen::Matrix3d linear = Eigen::Matrix3d::Zero();
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = joints_[i][k];
      if (j < 0) continue;
      linear += weights_[i][k] * blend_linear_[j];
      offset += weights_[i][k] * blend_offset_[j];
    }
    posed_[i] = linear * (rest_vertices_[i] + shape_delta_[i]) + offset;
  }
}

void SkinningEvaluator::VertexJacobians(int vertex, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
                                        Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales,
                                        Eigen::Matrix<double, 3, kNumShapeOffsets>* d_shape_offsets) const {
  if (d_pose) d_pose->setZero();
  if (d_bone_scales) d_bone_scales->setZero();
  if (d_shape_offsets) d_shape_offsets->setZero();
  Eigen::Matrix<double, 3, kNumPoseDofs> d_pose_j;
  Eigen::Matrix<double, 3, kNumBoneScales> d_origin;
  for (int k = 0; k < kMaxInfluences; ++k) {
    const int j = joints_[vertex][k];
    if (j < 0) continue;
    const double w = weights_[vertex][k];
    const Eigen::Isometry3d& frame = kinematics_.world_from_joint(j);
    const Eigen::Vector3d local = LocalOffset(vertex, k);
    // The vertex as joint j alone would place it: rigidly attached to j's frame.
    const Eigen::Vector3d x = frame.linear() * (segment_scale_[j] * local) + frame.translation();
    if (d_pose) {
      kinematics_.AttachedPointPoseJacobian(j, x, &d_pose_j);
      *d_pose += w * d_pose_j;
    }
    if (d_bone_scales) {
      kinematics_.JointJacobians(j, nullptr, &d_origin);
      *d_bone_scales += w * (d_origin + (frame.linear() * local) * kinematics_.SegmentScaleGradient(j).transpose());
    }
    if (d_shape_offsets && shape_basis_t_.size() != 0) {
      *d_shape_offsets += (w * segment_scale_[j]) * frame.linear() * shape_basis_t_.middleCols<3>(3 * vertex).transpose();
    }
  }
}

}  // namespace d3p
