#pragma once

// d3p's 45-DOF kinematic skeleton (docs/body_model.md has the table and its
// sources). θ = [root translation (3, m, world), root rotation (3, axis-angle,
// world_from_body), then 39 joint angles in radians].
//
// Body frame (at rest): x forward (the subject faces +x), y to the subject's
// left, z up; the rest pose is the measurement A-pose. Each joint angle turns
// about an axis fixed in its parent segment, defined at rest from the bone's
// direction so that a positive angle is the anatomical motion named in the
// DOF's name (flexion, abduction, internal rotation, ...), mirrored between
// left and right. The angles of a joint compose in table order:
// parent_from_joint = Translate(scaled offset) · R(a1, θ1) · R(a2, θ2) · R(a3, θ3).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

inline constexpr int kNumPoseDofs = 45;
inline constexpr int kNumRootDofs = 6;
inline constexpr int kNumBoneScales = 8;
inline constexpr int kMaxJoints = 64;  // joints of a skeleton (the default has fewer)

using PoseVector = Eigen::Matrix<double, kNumPoseDofs, 1>;
using BoneScaleVector = Eigen::Matrix<double, kNumBoneScales, 1>;

// What a positive angle does to the distal segment, relative to its rest
// direction d: the rotation axis is derived from d and the body axes.
enum class DofMotion {
  kFlexForward,   // moves the distal end forward (+x): axis d × x
  kFlexBackward,  // moves it backward: axis −(d × x) (knee)
  kToLateral,     // moves it away from the midline (left side: +y): axis d × y
  kToMedial,      // moves it toward the midline: axis −(d × y) (wrist flexion, palms in)
  kUp,            // moves it up (+z): axis d × z (clavicle elevation, dorsiflexion)
  kTwistInward,   // turns the front (+x) toward the midline: axis d (left side)
  kInvert,        // turns the sole toward the midline: axis −d (left side; ankle inversion)
  kTwistLeft,     // central joints: turns the front toward the subject's left: axis d
  kBendLeft,      // central joints: bends toward the subject's left: axis d × y
};

// "flex forward", "to lateral", ...: what a positive angle does, for tables.
std::string_view DofMotionDescription(DofMotion motion);

struct DofSpec {
  std::string name;  // e.g. "left_shoulder_flexion"
  DofMotion motion;
  double lower = 0;  // radians, in joint coordinates (anatomical range − rest offset)
  double upper = 0;
};

enum class Side { kCenter, kLeft, kRight };

struct JointSpec {
  std::string name;
  int parent = -1;  // -1 for the root (pelvis)
  Side side = Side::kCenter;
  int child = -1;            // joint whose rest position gives the bone direction d
  int bone_scale_group = 0;  // α index scaling the offset from the parent (0 = overall only)
  std::vector<DofSpec> dofs;
  int first_dof = 0;  // index in θ
};

class Skeleton {
 public:
  // The 25 joints / 45 DOF of docs/body_model.md.
  static const Skeleton& Default();

  int num_joints() const { return static_cast<int>(joints_.size()); }
  const std::vector<JointSpec>& joints() const { return joints_; }
  const JointSpec& joint(int index) const { return joints_[index]; }
  int FindJoint(std::string_view name) const;  // -1 when absent
  int FindDof(std::string_view name) const;    // index in θ, -1 when absent
  const std::string& DofName(int dof) const { return dof_names_[dof]; }

  const PoseVector& lower() const { return lower_; }
  const PoseVector& upper() const { return upper_; }
  // θ with every joint angle clamped into its limits (root DOFs untouched).
  PoseVector Clamp(const PoseVector& pose) const;
  // The rest pose (A-pose): all zeros.
  static PoseVector RestPose() { return PoseVector::Zero(); }
  // T-pose: shoulders abducted to horizontal, in joint coordinates.
  PoseVector TPose() const;
  // The mirror image of a pose in the body's sagittal plane (y → −y): left and
  // right DOFs swap (their axes are mirrored, so the angles carry over), the
  // central bend and twist angles and the root's y translation change sign,
  // and the root rotation r becomes (−r_x, r_y, −r_z). For flip augmentation.
  PoseVector MirrorPose(const PoseVector& pose) const;

 private:
  explicit Skeleton(std::vector<JointSpec> joints);
  std::vector<JointSpec> joints_;
  std::array<std::string, kNumPoseDofs> dof_names_;
  PoseVector lower_, upper_;
};

// The DOF table (index, joint, DOF, motion, limits in degrees) as text, or as
// a markdown table for docs/body_model.md.
std::string DescribeSkeleton(const Skeleton& skeleton, bool markdown);

// Rest joint positions (metres, body frame, A-pose). The body model supplies
// its own; Proportional() places them from segment-length fractions of
// stature (Drillis, Contini & Bluestein 1964), feet hip-width apart, arms 45°
// down, for use before a model exists and in tests.
struct SkeletonRest {
  std::vector<Eigen::Vector3d> joint_positions;  // one per skeleton joint

  static SkeletonRest Proportional(const Skeleton& skeleton, double stature_m = 1.70);
};

// Evaluates the skeleton. Allocation-free after the first call with a given
// skeleton (all buffers are members).
class SkeletonKinematics {
 public:
  SkeletonKinematics(const Skeleton& skeleton, const SkeletonRest& rest);

  // Bone scales: the offset from a joint's parent is multiplied by
  // (1 + α[0]) · (1 + α[group]) (group 0 is the overall scale alone).
  void Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales);

  const Eigen::Isometry3d& world_from_joint(int joint) const { return world_from_joint_[joint]; }
  Eigen::Vector3d JointPosition(int joint) const { return world_from_joint_[joint].translation(); }
  // d(joint position)/dθ (3 × 45) and d/dα (3 × 8), analytic, for the last Evaluate().
  void JointJacobians(int joint, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
                      Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales) const;

  // The scale of joint j's own segment (the bone to its child; its own offset
  // scale for end joints), and its gradient with respect to α.
  double SegmentScale(int joint) const;
  BoneScaleVector SegmentScaleGradient(int joint) const;
  const Skeleton& skeleton() const { return skeleton_; }
  const PoseVector& pose() const { return pose_; }
  const BoneScaleVector& bone_scales() const { return bone_scales_; }
  // d(x)/dθ for a point x rigidly attached to `joint`'s frame (3 × 45).
  void AttachedPointPoseJacobian(int joint, const Eigen::Vector3d& x,
                                 Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const;
  // d/dθ of a blend Σ_i weights[i] · points[i] of `count` points, point i
  // rigidly attached to joints[i] (linear blend skinning, or a blend of such
  // blends). A DOF of joint m turns the point by ω × (y_m − W_m p_m), with
  // y_m and W_m the weighted points and weights attached below m: one pass up
  // the tree, one cross product per DOF, however many points.
  void BlendedPointPoseJacobian(const int* joints, const double* weights,
                                const Eigen::Vector3d* points, int count,
                                Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const;

  // The rotation axis of a DOF in its parent segment's rest frame (unit).
  const Eigen::Vector3d& DofAxis(int dof) const { return dof_axes_[dof]; }

 private:
  // d(scale of joint's offset from its parent)/dα.
  BoneScaleVector OffsetScaleGradient(int joint) const;

  const Skeleton& skeleton_;
  std::vector<Eigen::Vector3d> rest_offsets_;  // from the parent, body frame
  std::array<Eigen::Vector3d, kNumPoseDofs> dof_axes_;
  // Per evaluation:
  std::vector<Eigen::Isometry3d> world_from_joint_;
  std::array<Eigen::Vector3d, kNumPoseDofs> world_axes_;  // each joint-angle axis in world
  // d(root rotation)/d(its angle-axis) as world angular velocities: R J_r(r).
  Eigen::Matrix3d root_axes_ = Eigen::Matrix3d::Identity();
  std::vector<double> scale_;  // per-joint offset scale
  BoneScaleVector bone_scales_ = BoneScaleVector::Zero();
  PoseVector pose_ = PoseVector::Zero();
};

}  // namespace d3p
