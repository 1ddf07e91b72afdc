#pragma once

// Linear blend skinning with bone scales and a vertex-offset shape basis, as
// in the paper: v_i = Σ_j w_ij T_j(θ) · (S_j(α) ⊗ (Q_i(β) ⊕ v̂_ij)), where v̂_ij is
// the rest vertex in joint j's rest frame, Q(β) the shape offsets, S_j(α) the
// scale of joint j's segment and T_j(θ) the joint's posed frame. At most four
// joints influence a vertex (sparse weights).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "body/skeleton.h"

namespace d3p {

inline constexpr int kMaxInfluences = 4;
inline constexpr int kNumShapeOffsets = 26;
using ShapeOffsetVector = Eigen::Matrix<double, kNumShapeOffsets, 1>;

struct SkinnedMesh {
  std::vector<Eigen::Vector3d> rest_vertices;  // body frame, metres, A-pose, α = β = 0
  // Per vertex, up to four (joint, weight); unused slots have joint −1 and weight 0.
  std::vector<std::array<int, kMaxInfluences>> influence_joints;
  std::vector<std::array<double, kMaxInfluences>> influence_weights;
  // Vertex offsets per unit β in the rest frame (metres): rows 3i..3i+2 are
  // vertex i's x, y, z; 26 columns. Empty means no shape offsets.
  Eigen::MatrixXd shape_basis;

  int num_vertices() const { return static_cast<int>(rest_vertices.size()); }
  // Weights non-negative, summing to 1 (within 1e-6), joints valid, sizes consistent.
  bool Check(int num_joints, std::string* why) const;
};

// Evaluates a skinned mesh. All buffers are allocated in the constructor:
// Evaluate() and VertexJacobians() allocate nothing.
class SkinningEvaluator {
 public:
  // Copies what it needs; throws d3p::Error when !mesh.Check().
  SkinningEvaluator(const Skeleton& skeleton, const SkeletonRest& rest, const SkinnedMesh& mesh);

  void Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales,
                const ShapeOffsetVector& shape_offsets);

  const std::vector<Eigen::Vector3d>& vertices() const { return posed_; }
  const SkeletonKinematics& kinematics() const { return kinematics_; }

  // d(vertex)/dθ (3 × 45), /dα (3 × 8), /dβ (3 × 26) at the last Evaluate(); any may be null.
  void VertexJacobians(int vertex, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
                       Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales,
                       Eigen::Matrix<double, 3, kNumShapeOffsets>* d_shape_offsets) const;

 private:
  // Vertex i's offset in joint j's rest frame, with β applied (before scaling).
  Eigen::Vector3d LocalOffset(int vertex, int slot) const;

  SkeletonKinematics kinematics_;
  std::vector<std::array<int, kMaxInfluences>> joints_;
  std::vector<std::array<double, kMaxInfluences>> weights_;
  std::vector<Eigen::Vector3d> rest_vertices_;
  std::vector<Eigen::Vector3d> rest_joints_;
  // Per joint, for the last Evaluate(): x ↦ blend_linear_j x + blend_offset_j maps a
  // shaped rest vertex to where joint j alone would put it (S_j R_j and o_j − S_j R_j r_j).
  std::vector<Eigen::Matrix3d> blend_linear_;
  std::vector<Eigen::Vector3d> blend_offset_;
  // The basis transposed (26 × 3N): each vertex's 78 numbers lie together in memory.
  Eigen::MatrixXd shape_basis_t_;
  ShapeOffsetVector shape_offsets_ = ShapeOffsetVector::Zero();
  std::vector<Eigen::Vector3d> shape_delta_;  // Q_i(β) for the last Evaluate()
  std::vector<Eigen::Vector3d> posed_;
  std::vector<double> segment_scale_;          // S_j(α) per joint
};

}  // namespace d3p
