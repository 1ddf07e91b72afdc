#include "body/skinning.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>

#include "core/error.h"

namespace d3p {

ShapeBasis ShapeBasis::FromDense(const Eigen::MatrixXd& dense, double drop_below) {
  D3P_REQUIRE(dense.cols() == kNumShapeOffsets && dense.rows() % 3 == 0)
      << "dense basis " << dense.rows() << "x" << dense.cols();
  ShapeBasis b;
  const int n = static_cast<int>(dense.rows() / 3);
  b.vertex_start.push_back(0);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kNumShapeOffsets; ++k) {
      const Eigen::Vector3d o = dense.block<3, 1>(3 * i, k);
      if (o.norm() > drop_below) {
        b.component.push_back(k);
        b.offset.push_back(o);
      }
    }
    b.vertex_start.push_back(static_cast<int>(b.component.size()));
  }
  return b;
}

Eigen::MatrixXd ShapeBasis::ToDense(int num_vertices) const {
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(3 * num_vertices, kNumShapeOffsets);
  if (empty()) return dense;
  for (int i = 0; i < num_vertices; ++i) {
    for (int e = vertex_start[i]; e < vertex_start[i + 1]; ++e)
      dense.block<3, 1>(3 * i, component[e]) += offset[e];
  }
  return dense;
}

int KeepLargestInfluences(const std::map<int, double>& weights,
                          std::array<int, kMaxInfluences>* joints,
                          std::array<double, kMaxInfluences>* values,
                          const std::function<int(int)>& tie_rank) {
  D3P_REQUIRE(!weights.empty()) << "no influences to keep";
  std::vector<std::tuple<double, int, int>> sorted;  // (weight, rank, joint), largest first
  for (const auto& [joint, w] : weights)
    sorted.emplace_back(w, tie_rank ? tie_rank(joint) : joint, joint);
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const int dropped = std::max(0, static_cast<int>(sorted.size()) - kMaxInfluences);
  sorted.resize(std::min<size_t>(sorted.size(), kMaxInfluences));
  double sum = 0;
  for (const auto& e : sorted) sum += std::get<0>(e);
  joints->fill(-1);
  values->fill(0.0);
  for (size_t k = 0; k < sorted.size(); ++k) {
    (*joints)[k] = std::get<2>(sorted[k]);
    (*values)[k] = std::get<0>(sorted[k]) / sum;
  }
  return dropped;
}

bool SkinnedMesh::Check(int num_joints, std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  const size_t n = rest_vertices.size();
  if (influence_joints.size() != n || influence_weights.size() != n) {
    return fail("influences for " + std::to_string(influence_joints.size()) +
                " vertices, mesh has " + std::to_string(n));
  }
  if (!shape_basis.empty()) {
    const ShapeBasis& b = shape_basis;
    if (b.vertex_start.size() != n + 1 || b.vertex_start.front() != 0 ||
        b.vertex_start.back() != static_cast<int>(b.component.size()) ||
        b.component.size() != b.offset.size()) {
      return fail("shape basis has " + std::to_string(b.vertex_start.size()) + " row starts and " +
                  std::to_string(b.component.size()) + " entries for " + std::to_string(n) +
                  " vertices");
    }
    for (size_t i = 0; i < n; ++i) {
      if (b.vertex_start[i + 1] < b.vertex_start[i])
        return fail("shape basis row starts decrease at vertex " + std::to_string(i));
    }
    for (size_t e = 0; e < b.component.size(); ++e) {
      if (b.component[e] < 0 || b.component[e] >= kNumShapeOffsets) {
        return fail("shape basis entry " + std::to_string(e) + ": component " +
                    std::to_string(b.component[e]));
      }
      if (!b.offset[e].allFinite())
        return fail("shape basis entry " + std::to_string(e) + " is not finite");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!rest_vertices[i].allFinite())
      return fail("vertex " + std::to_string(i) + " is not finite");
    double sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = influence_joints[i][k];
      const double w = influence_weights[i][k];
      if (!(w >= 0) || !std::isfinite(w))
        return fail("vertex " + std::to_string(i) + ": weight " + FormatDouble(w));
      if (j < -1 || j >= num_joints)
        return fail("vertex " + std::to_string(i) + ": joint " + std::to_string(j));
      if (j == -1 && w != 0) return fail("vertex " + std::to_string(i) + ": weight on no joint");
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-6) {
      return fail("vertex " + std::to_string(i) + ": weights sum to " + FormatDouble(sum) +
                  ", not 1");
    }
  }
  return true;
}

SkinningEvaluator::SkinningEvaluator(const Skeleton& skeleton, const SkeletonRest& rest,
                                     const SkinnedMesh& mesh)
    : kinematics_(skeleton, rest),
      joints_(mesh.influence_joints),
      weights_(mesh.influence_weights),
      shape_basis_(mesh.shape_basis) {
  std::string why;
  if (!mesh.Check(skeleton.num_joints(), &why)) throw Error("skinned mesh: " + why);
  const int n = mesh.num_vertices();
  rest_vertices_ = mesh.rest_vertices;
  rest_joints_ = rest.joint_positions;
  blend_linear_.assign(skeleton.num_joints(), Eigen::Matrix3d::Identity());
  blend_offset_.assign(skeleton.num_joints(), Eigen::Vector3d::Zero());
  posed_.assign(n, Eigen::Vector3d::Zero());
  segment_linear_.assign(skeleton.num_joints(), Eigen::Matrix3d::Identity());
  bone_axis_.assign(skeleton.num_joints(), Eigen::Vector3d::Zero());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int child = skeleton.joint(j).child;
    if (child >= 0) bone_axis_[j] = (rest_joints_[child] - rest_joints_[j]).normalized();
  }
  Evaluate(PoseVector::Zero(), BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
}

Eigen::Vector3d SkinningEvaluator::LocalOffset(int vertex, int slot) const {
  return rest_vertices_[vertex] + shape_basis_.Delta(vertex, shape_offsets_) -
         rest_joints_[joints_[vertex][slot]];
}

Eigen::Vector3d SkinningEvaluator::Vertex(int i) const {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (int k = 0; k < kMaxInfluences; ++k) {
    const int j = joints_[i][k];
    if (j < 0) continue;
    linear += weights_[i][k] * blend_linear_[j];
    offset += weights_[i][k] * blend_offset_[j];
  }
  return linear * (rest_vertices_[i] + shape_basis_.Delta(i, shape_offsets_)) + offset;
}

void SkinningEvaluator::Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales,
                                 const ShapeOffsetVector& shape_offsets) {
  EvaluateSkeleton(pose, bone_scales, shape_offsets);
  // Blend the joints' affine maps first, then apply one map per vertex.
  const int n = static_cast<int>(posed_.size());
  for (int i = 0; i < n; ++i) posed_[i] = Vertex(i);
}

void SkinningEvaluator::EvaluateSkeleton(const PoseVector& pose, const BoneScaleVector& bone_scales,
                                         const ShapeOffsetVector& shape_offsets) {
  kinematics_.Evaluate(pose, bone_scales);
  shape_offsets_ = shape_offsets;
  for (int j = 0; j < kinematics_.skeleton().num_joints(); ++j) {
    // The bone's group scales the skin along the bone; the overall scale in
    // every direction (a joint without a child: its scale in every direction).
    const double along = kinematics_.SegmentScale(j), overall = 1 + bone_scales[0];
    const Eigen::Vector3d& u = bone_axis_[j];
    segment_linear_[j] = u.isZero() ? Eigen::Matrix3d(along * Eigen::Matrix3d::Identity())
                                    : Eigen::Matrix3d(overall * Eigen::Matrix3d::Identity() +
                                                      (along - overall) * u * u.transpose());
    const Eigen::Isometry3d& frame = kinematics_.world_from_joint(j);
    blend_linear_[j] = frame.linear() * segment_linear_[j];
    blend_offset_[j] = frame.translation() - blend_linear_[j] * rest_joints_[j];
  }
}

void SkinningEvaluator::VertexJacobians(
    int vertex, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
    Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales,
    Eigen::Matrix<double, 3, kNumShapeOffsets>* d_shape_offsets) const {
  if (d_pose) {
    const double one = 1;
    BlendedPoint(&vertex, &one, 1, d_pose);
  }
  if (d_bone_scales) d_bone_scales->setZero();
  if (d_shape_offsets) d_shape_offsets->setZero();
  if (!d_bone_scales && !d_shape_offsets) return;
  Eigen::Matrix<double, 3, kNumBoneScales> d_origin;
  for (int k = 0; k < kMaxInfluences; ++k) {
    const int j = joints_[vertex][k];
    if (j < 0) continue;
    const double w = weights_[vertex][k];
    const Eigen::Isometry3d& frame = kinematics_.world_from_joint(j);
    const Eigen::Vector3d local = LocalOffset(vertex, k);
    if (d_bone_scales) {
      kinematics_.JointJacobians(j, nullptr, &d_origin);
      const Eigen::Vector3d& u = bone_axis_[j];
      const Eigen::Vector3d axial = u * u.dot(local), across = local - axial;
      *d_bone_scales += w * d_origin;
      if (u.isZero()) {
        *d_bone_scales +=
            w * (frame.linear() * local) * kinematics_.SegmentScaleGradient(j).transpose();
      } else {
        *d_bone_scales +=
            w * (frame.linear() * axial) * kinematics_.SegmentScaleGradient(j).transpose();
        d_bone_scales->col(0) += w * (frame.linear() * across);
      }
    }
    if (d_shape_offsets && !shape_basis_.empty()) {
      const Eigen::Matrix3d m = w * frame.linear() * segment_linear_[j];
      for (int e = shape_basis_.vertex_start[vertex]; e < shape_basis_.vertex_start[vertex + 1];
           ++e) {
        d_shape_offsets->col(shape_basis_.component[e]) += m * shape_basis_.offset[e];
      }
    }
  }
}

Eigen::Vector3d SkinningEvaluator::BlendedPoint(
    const int* vertices, const double* weights, int count,
    Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const {
  constexpr int kMaxCorners = 4;
  D3P_CHECK(count >= 0 && count <= kMaxCorners) << "BlendedPoint: " << count << " vertices";
  // Each corner's influences: the corner as that joint alone would place it.
  std::array<int, kMaxCorners * kMaxInfluences> joint{};
  std::array<double, kMaxCorners * kMaxInfluences> weight{};
  std::array<Eigen::Vector3d, kMaxCorners * kMaxInfluences> point;
  Eigen::Vector3d blended = Eigen::Vector3d::Zero();
  int n = 0;
  for (int c = 0; c < count; ++c) {
    const int vertex = vertices[c];
    const Eigen::Vector3d shaped =
        rest_vertices_[vertex] + shape_basis_.Delta(vertex, shape_offsets_);
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = joints_[vertex][k];
      if (j < 0) continue;
      joint[size_t(n)] = j;
      weight[size_t(n)] = weights[c] * weights_[vertex][k];
      point[size_t(n)] = blend_linear_[j] * shaped + blend_offset_[j];
      blended += weight[size_t(n)] * point[size_t(n)];
      ++n;
    }
  }
  if (d_pose) {
    kinematics_.BlendedPointPoseJacobian(joint.data(), weight.data(), point.data(), n, d_pose);
  }
  return blended;
}

}  // namespace d3p
