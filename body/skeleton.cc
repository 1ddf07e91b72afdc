#include "body/skeleton.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"
#include "core/rigid3.h"

namespace d3p {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// α groups (docs/body_model.md): 0 overall, 1 torso, 2 neck and head,
// 3 shoulder width, 4 upper arm, 5 forearm and hand, 6 thigh, 7 shin and foot.
enum Group { kOverall = 0, kTorso, kNeckHead, kShoulderWidth, kUpperArm, kForearm, kThigh, kShin };

// Anatomical range [lower, upper] in degrees, minus the rest pose's own angle.
DofSpec Dof(std::string name, DofMotion motion, double lower_deg, double upper_deg,
            double rest_deg = 0) {
  return DofSpec{std::move(name), motion, (lower_deg - rest_deg) * kDeg,
                 (upper_deg - rest_deg) * kDeg};
}

void AddArm(Side side, int spine_upper, std::vector<JointSpec>* joints) {
  const std::string s = side == Side::kLeft ? "left_" : "right_";
  const int clavicle = static_cast<int>(joints->size());
  // Ranges: sternoclavicular motion after Ludewig et al. 2009; glenohumeral and
  // the rest after AAOS 1965 / Norkin & White 2016. The A-pose holds the arm
  // 45° abducted, so abduction limits are shifted by 45°.
  joints->push_back({s + "clavicle",
                     spine_upper,
                     side,
                     clavicle + 1,
                     kShoulderWidth,
                     {Dof(s + "clavicle_elevation", DofMotion::kUp, -10, 40),
                      Dof(s + "clavicle_protraction", DofMotion::kFlexForward, -25, 20)}});
  joints->push_back({s + "shoulder",
                     clavicle,
                     side,
                     clavicle + 2,
                     kShoulderWidth,
                     {Dof(s + "shoulder_flexion", DofMotion::kFlexForward, -60, 180),
                      Dof(s + "shoulder_abduction", DofMotion::kToLateral, -30, 180, 45),
                      Dof(s + "shoulder_internal_rotation", DofMotion::kTwistInward, -90, 70)}});
  joints->push_back({s + "elbow",
                     clavicle + 1,
                     side,
                     clavicle + 4,
                     kUpperArm,
                     {Dof(s + "elbow_flexion", DofMotion::kFlexForward, 0, 150)}});
  // The forearm's twist sits at the elbow (zero offset) so that skinning can
  // spread it along the forearm; neutral is thumb forward, palm toward the thigh.
  joints->push_back({s + "forearm_twist",
                     clavicle + 2,
                     side,
                     clavicle + 4,
                     kOverall,
                     {Dof(s + "forearm_pronation", DofMotion::kTwistInward, -80, 80)}});
  joints->push_back({s + "wrist",
                     clavicle + 3,
                     side,
                     clavicle + 5,
                     kForearm,
                     {Dof(s + "wrist_flexion", DofMotion::kToMedial, -70, 80),
                      Dof(s + "wrist_radial_deviation", DofMotion::kFlexForward, -30, 20)}});
  joints->push_back({s + "hand_end", clavicle + 4, side, -1, kForearm, {}});
}

void AddLeg(Side side, std::vector<JointSpec>* joints) {
  const std::string s = side == Side::kLeft ? "left_" : "right_";
  const int hip = static_cast<int>(joints->size());
  joints->push_back({s + "hip",
                     0,
                     side,
                     hip + 1,
                     kTorso,
                     {Dof(s + "hip_flexion", DofMotion::kFlexForward, -30, 120),
                      Dof(s + "hip_abduction", DofMotion::kToLateral, -30, 45),
                      Dof(s + "hip_internal_rotation", DofMotion::kTwistInward, -45, 45)}});
  joints->push_back({s + "knee",
                     hip,
                     side,
                     hip + 2,
                     kThigh,
                     {Dof(s + "knee_flexion", DofMotion::kFlexBackward, 0, 135)}});
  joints->push_back({s + "ankle",
                     hip + 1,
                     side,
                     hip + 3,
                     kShin,
                     {Dof(s + "ankle_dorsiflexion", DofMotion::kUp, -50, 20),
                      Dof(s + "ankle_inversion", DofMotion::kInvert, -15, 35)}});
  joints->push_back({s + "toe", hip + 2, side, -1, kShin, {}});
}

std::vector<JointSpec> DefaultJoints() {
  std::vector<JointSpec> j;
  j.push_back({"pelvis", -1, Side::kCenter, 1, kOverall, {}});
  // Thoracolumbar totals (AAOS: flexion 80, extension 25, lateral bending 35,
  // rotation 45) split between lumbar and thoracic after White & Panjabi 1990.
  j.push_back({"spine_lower",
               0,
               Side::kCenter,
               2,
               kTorso,
               {Dof("spine_lower_flexion", DofMotion::kFlexForward, -15, 50),
                Dof("spine_lower_bend_left", DofMotion::kBendLeft, -20, 20),
                Dof("spine_lower_twist_left", DofMotion::kTwistLeft, -10, 10)}});
  j.push_back({"spine_upper",
               1,
               Side::kCenter,
               3,
               kTorso,
               {Dof("spine_upper_flexion", DofMotion::kFlexForward, -10, 30),
                Dof("spine_upper_bend_left", DofMotion::kBendLeft, -15, 15),
                Dof("spine_upper_twist_left", DofMotion::kTwistLeft, -35, 35)}});
  // Cervical (AAOS): flexion 45, extension 45, lateral bending 45, rotation 60.
  j.push_back({"neck",
               2,
               Side::kCenter,
               4,
               kTorso,
               {Dof("neck_flexion", DofMotion::kFlexForward, -45, 45),
                Dof("neck_bend_left", DofMotion::kBendLeft, -45, 45),
                Dof("neck_twist_left", DofMotion::kTwistLeft, -60, 60)}});
  j.push_back({"head_top", 3, Side::kCenter, -1, kNeckHead, {}});
  AddArm(Side::kLeft, 2, &j);
  AddArm(Side::kRight, 2, &j);
  AddLeg(Side::kLeft, &j);
  AddLeg(Side::kRight, &j);
  return j;
}

// The left-side (or central) axis for a motion of a segment with rest direction d.
Eigen::Vector3d MotionAxis(DofMotion motion, const Eigen::Vector3d& d) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  switch (motion) {
    case DofMotion::kFlexForward:
      return d.cross(x);
    case DofMotion::kFlexBackward:
      return -d.cross(x);
    case DofMotion::kToLateral:
      return d.cross(y);
    case DofMotion::kToMedial:
      return -d.cross(y);
    case DofMotion::kUp:
      return d.cross(z);
    case DofMotion::kTwistInward:
      return d;
    case DofMotion::kInvert:
      return -d;
    case DofMotion::kTwistLeft:
      return d;
    case DofMotion::kBendLeft:
      return d.cross(y);
  }
  return d;
}

}  // namespace

std::string_view DofMotionDescription(DofMotion motion) {
  switch (motion) {
    case DofMotion::kFlexForward:
      return "distal end forward";
    case DofMotion::kFlexBackward:
      return "distal end backward";
    case DofMotion::kToLateral:
      return "away from the midline";
    case DofMotion::kToMedial:
      return "toward the midline";
    case DofMotion::kUp:
      return "distal end up";
    case DofMotion::kTwistInward:
      return "front turns toward the midline";
    case DofMotion::kInvert:
      return "sole turns toward the midline";
    case DofMotion::kTwistLeft:
      return "front turns to the subject's left";
    case DofMotion::kBendLeft:
      return "bends to the subject's left";
  }
  return "?";
}

std::string DescribeSkeleton(const Skeleton& skeleton, bool markdown) {
  std::ostringstream s;
  char line[256];
  if (markdown) {
    s << "| θ index | joint | DOF | positive angle | lower (°) | upper (°) "
         "|\n|---:|---|---|---|---:|---:|\n";
    s << "| 0–2 | pelvis | root translation (world, m) | | | |\n";
    s << "| 3–5 | pelvis | root rotation (axis-angle, world_from_body) | | | |\n";
  } else {
    s << skeleton.num_joints() << " joints, " << kNumPoseDofs
      << " DOF (0-5: root translation, rotation)\n";
  }
  for (const JointSpec& j : skeleton.joints()) {
    for (size_t k = 0; k < j.dofs.size(); ++k) {
      const DofSpec& d = j.dofs[k];
      const int index = j.first_dof + static_cast<int>(k);
      if (markdown) {
        std::snprintf(line, sizeof(line), "| %d | %s | %s | %s | %.0f | %.0f |\n", index,
                      j.name.c_str(), d.name.c_str(),
                      std::string(DofMotionDescription(d.motion)).c_str(), d.lower / kDeg,
                      d.upper / kDeg);
      } else {
        std::snprintf(line, sizeof(line), "%3d  %-18s %-32s %7.0f %7.0f  %s\n", index,
                      j.name.c_str(), d.name.c_str(), d.lower / kDeg, d.upper / kDeg,
                      std::string(DofMotionDescription(d.motion)).c_str());
      }
      s << line;
    }
  }
  return s.str();
}

const Skeleton& Skeleton::Default() {
  static const Skeleton skeleton(DefaultJoints());
  return skeleton;
}

Skeleton::Skeleton(std::vector<JointSpec> joints) : joints_(std::move(joints)) {
  static constexpr const char* kRootNames[] = {"root_tx", "root_ty", "root_tz",
                                               "root_rx", "root_ry", "root_rz"};
  lower_.setConstant(-std::numeric_limits<double>::infinity());
  upper_.setConstant(std::numeric_limits<double>::infinity());
  for (int i = 0; i < kNumRootDofs; ++i) dof_names_[i] = kRootNames[i];
  int next = kNumRootDofs;
  D3P_CHECK(num_joints() <= kMaxJoints) << "skeleton has more than " << kMaxJoints << " joints";
  for (int index = 0; index < num_joints(); ++index) {
    JointSpec& j = joints_[size_t(index)];
    // Kinematics pose parents first and sweeps subtrees from the last joint up.
    D3P_CHECK(j.parent < index && (index == 0) == (j.parent < 0))
        << "joint " << j.name << ": the root comes first and every parent before its children";
    j.first_dof = next;
    for (const DofSpec& d : j.dofs) {
      D3P_CHECK(next < kNumPoseDofs) << "skeleton has more than 45 DOF";
      dof_names_[next] = d.name;
      lower_[next] = d.lower;
      upper_[next] = d.upper;
      ++next;
    }
  }
  D3P_CHECK(next == kNumPoseDofs) << "skeleton must have exactly 45 DOF, has " << next;
}

int Skeleton::FindJoint(std::string_view name) const {
  for (int i = 0; i < num_joints(); ++i) {
    if (joints_[i].name == name) return i;
  }
  return -1;
}

int Skeleton::FindDof(std::string_view name) const {
  for (int i = 0; i < kNumPoseDofs; ++i) {
    if (dof_names_[i] == name) return i;
  }
  return -1;
}

PoseVector Skeleton::Clamp(const PoseVector& pose) const {
  PoseVector out = pose;
  for (int i = kNumRootDofs; i < kNumPoseDofs; ++i)
    out[i] = std::clamp(pose[i], lower_[i], upper_[i]);
  return out;
}

PoseVector Skeleton::TPose() const {
  PoseVector pose = RestPose();
  pose[FindDof("left_shoulder_abduction")] = 45 * kDeg;
  pose[FindDof("right_shoulder_abduction")] = 45 * kDeg;
  return pose;
}

PoseVector Skeleton::MirrorPose(const PoseVector& pose) const {
  PoseVector out = pose;
  out[1] = -pose[1];
  out[3] = -pose[3];
  out[5] = -pose[5];
  for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) {
    const std::string& name = dof_names_[d];
    if (name.starts_with("left_"))
      out[FindDof("right_" + name.substr(5))] = pose[d];
    else if (name.starts_with("right_"))
      out[FindDof("left_" + name.substr(6))] = pose[d];
    else if (name.ends_with("_bend_left") || name.ends_with("_twist_left"))
      out[d] = -pose[d];
  }
  return out;
}

SkeletonRest SkeletonRest::Proportional(const Skeleton& skeleton, double stature_m) {
  const double h = stature_m;
  SkeletonRest rest;
  rest.joint_positions.assign(skeleton.num_joints(), Eigen::Vector3d::Zero());
  auto set = [&](const std::string& name, double x, double y, double z) {
    const int j = skeleton.FindJoint(name);
    D3P_REQUIRE(j >= 0) << "no joint " << name;
    rest.joint_positions[j] = Eigen::Vector3d(x, y, z) * h;
  };
  const double s45 = std::sqrt(0.5);
  set("pelvis", 0, 0, 0.55);
  set("spine_lower", 0, 0, 0.60);
  set("spine_upper", 0, 0, 0.72);
  set("neck", 0, 0, 0.845);
  set("head_top", 0.012, 0, 1.0);
  for (double side : {1.0, -1.0}) {
    const std::string s = side > 0 ? "left_" : "right_";
    const double shoulder_y = 0.259 / 2, shoulder_z = 0.818;
    const double elbow_y = shoulder_y + 0.186 * s45, elbow_z = shoulder_z - 0.186 * s45;
    const double wrist_y = elbow_y + 0.146 * s45, wrist_z = elbow_z - 0.146 * s45;
    set(s + "clavicle", 0.018, side * 0.012, 0.812);
    set(s + "shoulder", 0, side * shoulder_y, shoulder_z);
    set(s + "elbow", 0, side * elbow_y, elbow_z);
    set(s + "forearm_twist", 0, side * elbow_y, elbow_z);
    set(s + "wrist", 0, side * wrist_y, wrist_z);
    set(s + "hand_end", 0, side * (wrist_y + 0.108 * s45), wrist_z - 0.108 * s45);
    set(s + "hip", 0, side * 0.053, 0.52);
    set(s + "knee", 0, side * 0.053, 0.285);
    set(s + "ankle", 0, side * 0.053, 0.039);
    set(s + "toe", 0.09, side * 0.058, 0.012);
  }
  return rest;
}

SkeletonKinematics::SkeletonKinematics(const Skeleton& skeleton, const SkeletonRest& rest)
    : skeleton_(skeleton) {
  const int n = skeleton.num_joints();
  D3P_REQUIRE(n <= kMaxJoints) << "skeleton has " << n << " joints, at most " << kMaxJoints;
  D3P_REQUIRE(static_cast<int>(rest.joint_positions.size()) == n)
      << "rest pose has " << rest.joint_positions.size() << " joints, skeleton " << n;
  rest_offsets_.resize(n);
  world_from_joint_.resize(n);
  scale_.resize(n);
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (int j = 0; j < n; ++j) {
    const JointSpec& spec = skeleton.joint(j);
    rest_offsets_[j] =
        spec.parent < 0
            ? rest.joint_positions[j]
            : Eigen::Vector3d(rest.joint_positions[j] - rest.joint_positions[spec.parent]);
    if (spec.dofs.empty()) continue;
    D3P_REQUIRE(spec.child >= 0) << "joint " << spec.name
                                 << " has DOFs but no child to orient them";
    Eigen::Vector3d d = rest.joint_positions[spec.child] - rest.joint_positions[j];
    D3P_REQUIRE(d.norm() > 1e-6) << "joint " << spec.name << " coincides with its child at rest";
    d.normalize();
    for (size_t k = 0; k < spec.dofs.size(); ++k) {
      const int dof = spec.first_dof + static_cast<int>(k);
      Eigen::Vector3d axis;
      if (spec.side == Side::kRight) {
        // Mirror: define on the reflected (left) segment, reflect the axis back
        // (an axis is a pseudo-vector: a → −M a).
        axis = -(mirror * MotionAxis(spec.dofs[k].motion, mirror * d));
      } else {
        axis = MotionAxis(spec.dofs[k].motion, d);
      }
      D3P_REQUIRE(axis.norm() > 1e-6)
          << "DOF " << spec.dofs[k].name << " has no axis at rest (bone along a body axis)";
      dof_axes_[dof] = axis.normalized();
    }
  }
  Evaluate(PoseVector::Zero(), BoneScaleVector::Zero());
}

void SkeletonKinematics::Evaluate(const PoseVector& pose, const BoneScaleVector& bone_scales) {
  pose_ = pose;
  bone_scales_ = bone_scales;
  const double overall = 1 + bone_scales[0];
  const Eigen::Vector3d r = pose.segment<3>(3);
  root_axes_ = AngleAxisToRotationMatrix(r) * AngleAxisRightJacobian(r);
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    const JointSpec& spec = skeleton_.joint(j);
    const int group = spec.bone_scale_group;
    scale_[j] = overall * (group == 0 ? 1.0 : 1 + bone_scales[group]);
    Eigen::Matrix3d rotation;
    Eigen::Vector3d origin;
    if (spec.parent < 0) {
      rotation = AngleAxisToRotationMatrix(r);
      origin = rest_offsets_[j] * overall + pose.head<3>();
    } else {
      const Eigen::Isometry3d& parent = world_from_joint_[spec.parent];
      rotation = parent.linear();
      origin = parent.translation() + parent.linear() * (rest_offsets_[j] * scale_[j]);
    }
    for (size_t k = 0; k < spec.dofs.size(); ++k) {
      const int dof = spec.first_dof + static_cast<int>(k);
      world_axes_[dof] = rotation * dof_axes_[dof];
      rotation = rotation * Eigen::AngleAxisd(pose[dof], dof_axes_[dof]).toRotationMatrix();
    }
    world_from_joint_[j].linear() = rotation;
    world_from_joint_[j].translation() = origin;
  }
}

double SkeletonKinematics::SegmentScale(int joint) const {
  const int child = skeleton_.joint(joint).child;
  return scale_[child >= 0 ? child : joint];
}

BoneScaleVector SkeletonKinematics::OffsetScaleGradient(int joint) const {
  const int group = skeleton_.joint(joint).bone_scale_group;
  BoneScaleVector d = BoneScaleVector::Zero();
  if (group == 0) {
    d[0] = 1;
  } else {
    d[0] = 1 + bone_scales_[group];
    d[group] = 1 + bone_scales_[0];
  }
  return d;
}

BoneScaleVector SkeletonKinematics::SegmentScaleGradient(int joint) const {
  const int child = skeleton_.joint(joint).child;
  return OffsetScaleGradient(child >= 0 ? child : joint);
}

void SkeletonKinematics::AttachedPointPoseJacobian(
    int joint, const Eigen::Vector3d& x, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const {
  const double one = 1;
  BlendedPointPoseJacobian(&joint, &one, &x, 1, d_pose);
}

void SkeletonKinematics::BlendedPointPoseJacobian(
    const int* joints, const double* weights, const Eigen::Vector3d* points, int count,
    Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose) const {
  std::array<bool, kMaxJoints> touched{};
  std::array<double, kMaxJoints> weight;
  std::array<Eigen::Vector3d, kMaxJoints> sum;
  int deepest = 0;
  for (int i = 0; i < count; ++i) {
    const int j = joints[i];
    if (!touched[size_t(j)]) {
      touched[size_t(j)] = true;
      weight[size_t(j)] = 0;
      sum[size_t(j)].setZero();
    }
    weight[size_t(j)] += weights[i];
    sum[size_t(j)] += weights[i] * points[i];
    deepest = std::max(deepest, j);
  }
  d_pose->setZero();
  // Children come after their parents, so a descending sweep sees every
  // joint's subtree complete before handing it up.
  for (int m = deepest; m >= 0; --m) {
    if (!touched[size_t(m)]) continue;
    const JointSpec& spec = skeleton_.joint(m);
    const Eigen::Vector3d lever = sum[size_t(m)] - weight[size_t(m)] * JointPosition(m);
    for (size_t k = 0; k < spec.dofs.size(); ++k) {
      const int dof = spec.first_dof + static_cast<int>(k);
      d_pose->col(dof) = world_axes_[size_t(dof)].cross(lever);
    }
    const int parent = spec.parent;
    if (parent < 0) {
      d_pose->leftCols<3>().diagonal().setConstant(weight[size_t(m)]);
      for (int k = 0; k < 3; ++k) d_pose->col(3 + k) = root_axes_.col(k).cross(lever);
      continue;
    }
    if (!touched[size_t(parent)]) {
      touched[size_t(parent)] = true;
      weight[size_t(parent)] = 0;
      sum[size_t(parent)].setZero();
    }
    weight[size_t(parent)] += weight[size_t(m)];
    sum[size_t(parent)] += sum[size_t(m)];
  }
}

void SkeletonKinematics::JointJacobians(
    int joint, Eigen::Matrix<double, 3, kNumPoseDofs>* d_pose,
    Eigen::Matrix<double, 3, kNumBoneScales>* d_bone_scales) const {
  // A joint is rigidly attached to its own frame (its own angles leave it in place).
  if (d_pose) AttachedPointPoseJacobian(joint, JointPosition(joint), d_pose);
  if (!d_bone_scales) return;
  d_bone_scales->setZero();
  // Each offset on the path from the root scales with its group.
  for (int m = joint; m >= 0; m = skeleton_.joint(m).parent) {
    const int parent = skeleton_.joint(m).parent;
    const Eigen::Vector3d world_offset =
        parent < 0 ? rest_offsets_[m]
                   : Eigen::Vector3d(world_from_joint_[parent].linear() * rest_offsets_[m]);
    *d_bone_scales += world_offset * OffsetScaleGradient(m).transpose();
  }
}

}  // namespace d3p
