#pragma once

// Linear blend skinning with bone scales and a vertex-offset shape basis, as
// in the paper: v_i = Σ_j w_ij T_j(θ) · (S_j(α) ⊗ (Q_i(β) ⊕ v̂_ij)), where v̂_ij is
// the rest vertex in joint j's rest frame, Q(β) the shape offsets, S_j(α) the
// scale of joint j's segment and T_j(θ) the joint's posed frame. At most four
// joints influence a vertex (sparse weights).

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "body/skeleton.h"

namespace d3p {

inline constexpr int kMaxInfluences = 4;
inline constexpr int kNumShapeOffsets = 28;
using ShapeOffsetVector = Eigen::Matrix<double, kNumShapeOffsets, 1>;

// The β offsets Q(β), sparse by vertex (compressed rows): vertex i's entries
// are [vertex_start[i], vertex_start[i + 1]). The directions are local, so most
// vertices have few entries; an empty basis means no shape offsets.
struct ShapeBasis {
  std::vector<int> vertex_start;        // num_vertices + 1 entries, or none
  std::vector<int> component;           // β index of each entry
  std::vector<Eigen::Vector3d> offset;  // metres per unit β, rest frame

  bool empty() const { return vertex_start.empty(); }
  // Q_i(β) = Σ_k β_k Q_ik.
  Eigen::Vector3d Delta(int vertex, const ShapeOffsetVector& beta) const {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    if (empty()) return d;
    for (int e = vertex_start[vertex]; e < vertex_start[vertex + 1]; ++e)
      d += beta[component[e]] * offset[e];
    return d;
  }
  // From a dense 3N × 28 matrix (rows 3i..3i+2 are vertex i); entries whose
  // offset norm is at most `drop_below` are left out.
  static ShapeBasis FromDense(const Eigen::MatrixXd& dense, double drop_below = 0);
  Eigen::MatrixXd ToDense(int num_vertices) const;
};

// The four largest of `weights` (joint → weight > 0, not empty), renormalised
// to sum to 1, into one vertex's influence slots (unused: joint −1, weight 0).
// Ties go to the larger `tie_rank(joint)` (default: the joint index), then the
// larger joint. Returns how many influences were dropped.
int KeepLargestInfluences(const std::map<int, double>& weights,
                          std::array<int, kMaxInfluences>* joints,
                          std::array<double, kMaxInfluences>* values,
                          const std::function<int(int)>& tie_rank = {});

struct SkinnedMesh {
  std::vector<Eigen::Vector3d> rest_vertices;  // body frame, metres, A-pose, α = β = 0
  // Per vertex, up to four (joint, weight); unused slots have joint −1 and weight 0.
  std::vector<std::array<int, kMaxInfluences>> influence_joints;
  std::vector<std::array<double, kMaxInfluences>> influence_weights;
  ShapeBasis shape_basis;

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

  // Poses the skeleton and every vertex.
  void Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales,
                const ShapeOffsetVector& shape_offsets);
  // Poses the skeleton only; Vertex() and VertexJacobians() then work for any
  // vertex, vertices() keeps the last full evaluation.
  void EvaluateSkeleton(const PoseVector& pose, const BoneScaleVector& bone_scales,
                        const ShapeOffsetVector& shape_offsets);
  // One posed vertex at the last evaluation (either kind).
  Eigen::Vector3d Vertex(int vertex) const;

  const std::vector<Eigen::Vector3d>& vertices() const { return posed_; }
  const SkeletonKinematics& kinematics() const { return kinematics_; }

  // d(vertex)/dθ (3 × 45), /dα (3 × 8), /dβ (3 × 28) at the last Evaluate(); any may be null.
  void VertexJacobians(int vertex, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
                       Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales,
                       Eigen::Matrix<double, 3, kNumShapeOffsets>* d_shape_offsets) const;
  // A point blended from `count` (at most 4) vertices, Σ_c weights[c] · vertex c
  // (e.g. a face's corners with barycentric weights), and on request its
  // d/dθ (the blend of their VertexJacobians), in one pass over the skeleton.
  Eigen::Vector3d BlendedPoint(const int* vertices, const double* weights, int count,
                               Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const;

 private:
  // Vertex i's offset in joint j's rest frame, with β applied (before scaling).
  Eigen::Vector3d LocalOffset(int vertex, int slot) const;

  SkeletonKinematics kinematics_;
  std::vector<std::array<int, kMaxInfluences>> joints_;
  std::vector<std::array<double, kMaxInfluences>> weights_;
  std::vector<Eigen::Vector3d> rest_vertices_;
  std::vector<Eigen::Vector3d> rest_joints_;
  // Per joint, for the last Evaluate(): x ↦ blend_linear_j x + blend_offset_j maps a
  // shaped rest vertex to where joint j alone would put it (R_j A_j and o_j − R_j A_j r_j, A_j the
  // segment's scaling).
  std::vector<Eigen::Matrix3d> blend_linear_;
  std::vector<Eigen::Vector3d> blend_offset_;
  ShapeBasis shape_basis_;
  ShapeOffsetVector shape_offsets_ = ShapeOffsetVector::Zero();
  std::vector<Eigen::Vector3d> posed_;
  // Per joint: its skin's scaling, S_j(α) along the bone to its child and
  // the overall scale across it (all S_j for a joint without a child).
  std::vector<Eigen::Matrix3d> segment_linear_;
  std::vector<Eigen::Vector3d> bone_axis_;  // unit, at rest; zero without a child
};

}  // namespace d3p
