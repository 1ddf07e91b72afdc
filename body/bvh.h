#pragma once

// BVH motion capture files (Biovision hierarchy): the joint tree with offsets
// and channels, and the per-frame channel values, with forward kinematics.
// Units are the file's own (CMU's BVHs use inches×(1/0.45) or centimetres);
// angles in files are degrees, in this API radians. A joint's local transform
// is Translate(offset + position channels) · R(c1) · R(c2) · R(c3) for its
// rotation channels in file order (intrinsic rotations, as BVH specifies).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;  // "End Site" joints are named "<parent>_end"
  int parent = -1;   // index into BvhMotion::joints, -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // column of its first channel in `values`
  bool end_site = false;
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // parents come before their children
  int num_channels = 0;
  double frame_time = 0;  // seconds
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
      values;  // frames × channels, as in the file

  int num_frames() const { return static_cast<int>(values.rows()); }
  // Index of the joint with this name, -1 if none.
  int FindJoint(std::string_view name) const;
  // Local transform of a joint at a frame (parent_from_joint).
  Eigen::Isometry3d LocalTransform(int joint, int frame) const;
  // world_from_joint for every joint at a frame; `out` is resized once.
  void ForwardKinematics(int frame, std::vector<Eigen::Isometry3d>* out) const;
};

// Throws d3p::Error naming `source`, the line and the problem.
BvhMotion ParseBvh(std::string_view text, std::string_view source);
BvhMotion ReadBvh(const std::filesystem::path& path);

}  // namespace d3p
