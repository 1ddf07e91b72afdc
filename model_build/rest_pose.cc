#include "model_build/rest_pose.h"

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace d3p {

std::map<std::string, Eigen::Vector3d> MeasurementAPoseDirections() {
  const double s45 = std::sqrt(0.5);
  std::map<std::string, Eigen::Vector3d> d;
  for (const auto& [side, y] : std::map<std::string, double>{{"left_", 1.0}, {"right_", -1.0}}) {
    for (const char* joint : {"shoulder", "elbow", "forearm_twist", "wrist"}) {
      d[side + joint] = Eigen::Vector3d(0, y * s45, -s45);
    }
    // Legs 4° out from vertical: the thighs of heavier bodies would otherwise touch.
    const double a = 4 * std::numbers::pi / 180;
    d[side + "hip"] = Eigen::Vector3d(0, y * std::sin(a), -std::cos(a));
    d[side + "knee"] = Eigen::Vector3d(0, y * std::sin(a), -std::cos(a));
  }
  return d;
}

RebasedBody RebaseRestPose(const Skeleton& skeleton, const SkeletonRest& rest,
                           const SkinnedMesh& mesh,
                           const std::map<std::string, Eigen::Vector3d>& segment_directions) {
  std::string why;
  if (!mesh.Check(skeleton.num_joints(), &why)) throw Error("skinned mesh: " + why);
  const int n = skeleton.num_joints();
  std::vector<Eigen::Matrix3d> rotation(
      n, Eigen::Matrix3d::Identity());  // world_from_joint, rest → new
  std::vector<Eigen::Vector3d> position(n);
  std::vector<bool> turned(n, false);
  for (const auto& [name, direction] : segment_directions) {
    const int j = skeleton.FindJoint(name);
    if (j < 0) ThrowInputError("rest pose", name, "unknown joint");
    if (skeleton.joint(j).child < 0)
      ThrowInputError("rest pose", name, "joint has no segment to turn");
    turned[j] = true;
  }
  for (int j = 0; j < n; ++j) {
    const int parent = skeleton.joint(j).parent;
    const Eigen::Matrix3d parent_rotation =
        parent < 0 ? Eigen::Matrix3d::Identity() : rotation[parent];
    position[j] =
        parent < 0
            ? rest.joint_positions[j]
            : Eigen::Vector3d(position[parent] + parent_rotation * (rest.joint_positions[j] -
                                                                    rest.joint_positions[parent]));
    rotation[j] = parent_rotation;
    if (!turned[j]) continue;
    const Eigen::Vector3d segment =
        rest.joint_positions[skeleton.joint(j).child] - rest.joint_positions[j];
    if (segment.norm() < 1e-9) continue;  // zero-length (the forearm twist at the elbow)
    const Eigen::Vector3d now = parent_rotation * segment;
    const Eigen::Quaterniond turn =
        Eigen::Quaterniond::FromTwoVectors(now, segment_directions.at(skeleton.joint(j).name));
    rotation[j] = turn.toRotationMatrix() * parent_rotation;
  }
  RebasedBody out;
  out.mesh = mesh;
  out.rest.joint_positions = position;
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    Eigen::Matrix3d blended = Eigen::Matrix3d::Zero();
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = mesh.influence_joints[i][k];
      if (j < 0) continue;
      const double w = mesh.influence_weights[i][k];
      v += w * (rotation[j] * (mesh.rest_vertices[i] - rest.joint_positions[j]) + position[j]);
      blended += w * rotation[j];
    }
    out.mesh.rest_vertices[i] = v;
    if (!mesh.shape_basis.empty()) {
      for (int e = mesh.shape_basis.vertex_start[i]; e < mesh.shape_basis.vertex_start[i + 1];
           ++e) {
        out.mesh.shape_basis.offset[e] = blended * mesh.shape_basis.offset[e];
      }
    }
  }
  return out;
}

}  // namespace d3p
