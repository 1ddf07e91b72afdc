#include "body/skeleton.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <set>

namespace d3p {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

class SkeletonTest : public ::testing::Test {
 protected:
  const Skeleton& skeleton = Skeleton::Default();
  SkeletonRest rest = SkeletonRest::Proportional(skeleton);
  SkeletonKinematics kinematics{skeleton, rest};

  Eigen::Vector3d Position(const std::string& joint) const {
    return kinematics.JointPosition(skeleton.FindJoint(joint));
  }
  // Where `joint` moves when `dof` alone turns by `degrees` from rest.
  Eigen::Vector3d Displacement(const std::string& dof, double degrees, const std::string& joint) {
    kinematics.Evaluate(PoseVector::Zero(), BoneScaleVector::Zero());
    const Eigen::Vector3d before = Position(joint);
    PoseVector pose = PoseVector::Zero();
    const int index = skeleton.FindDof(dof);
    EXPECT_GE(index, 0) << dof;
    pose[index] = degrees * kDeg;
    kinematics.Evaluate(pose, BoneScaleVector::Zero());
    return Position(joint) - before;
  }
};

TEST_F(SkeletonTest, HasFortyFiveNamedDofsWithLimits) {
  std::set<std::string> names;
  for (int i = 0; i < kNumPoseDofs; ++i) names.insert(skeleton.DofName(i));
  EXPECT_EQ(names.size(), 45u);
  int joint_dofs = 0;
  for (const JointSpec& j : skeleton.joints()) {
    EXPECT_LE(j.dofs.size(), 3u) << j.name;
    joint_dofs += static_cast<int>(j.dofs.size());
  }
  EXPECT_EQ(joint_dofs, 39);
  for (int i = kNumRootDofs; i < kNumPoseDofs; ++i) {
    EXPECT_LT(skeleton.lower()[i], skeleton.upper()[i]) << skeleton.DofName(i);
    EXPECT_LE(skeleton.lower()[i], 0)
        << skeleton.DofName(i) << ": the rest pose lies inside the limits";
    EXPECT_GE(skeleton.upper()[i], 0) << skeleton.DofName(i);
  }
  EXPECT_NEAR(skeleton.upper()[skeleton.FindDof("left_elbow_flexion")], 150 * kDeg, 1e-12);
  EXPECT_NEAR(skeleton.upper()[skeleton.FindDof("right_shoulder_abduction")], (180 - 45) * kDeg,
              1e-12);
}

TEST_F(SkeletonTest, ClampKeepsAnglesInsideLimitsAndLeavesTheRoot) {
  PoseVector pose = PoseVector::Constant(10.0);
  const PoseVector clamped = skeleton.Clamp(pose);
  for (int i = 0; i < kNumRootDofs; ++i) EXPECT_EQ(clamped[i], 10.0);
  for (int i = kNumRootDofs; i < kNumPoseDofs; ++i) EXPECT_EQ(clamped[i], skeleton.upper()[i]);
  EXPECT_EQ(skeleton.Clamp(-pose)[skeleton.FindDof("left_knee_flexion")], 0.0);
}

TEST_F(SkeletonTest, RestPoseReproducesTheRestJoints) {
  kinematics.Evaluate(Skeleton::RestPose(), BoneScaleVector::Zero());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    EXPECT_LT((kinematics.JointPosition(j) - rest.joint_positions[j]).norm(), 1e-12)
        << skeleton.joint(j).name;
    EXPECT_TRUE(kinematics.world_from_joint(j).linear().isIdentity(1e-12));
  }
}

TEST_F(SkeletonTest, PositiveAnglesAreTheNamedAnatomicalMotions) {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitX(), left = Eigen::Vector3d::UnitY(),
                        up = Eigen::Vector3d::UnitZ();
  struct Case {
    std::string dof, joint;
    Eigen::Vector3d direction;
  };
  const std::vector<Case> cases = {
      {"left_shoulder_flexion", "left_elbow", forward},
      {"right_shoulder_flexion", "right_elbow", forward},
      {"left_shoulder_abduction", "left_elbow", up},
      {"left_shoulder_abduction", "left_elbow", left},
      {"right_shoulder_abduction", "right_elbow", -left},
      {"right_shoulder_abduction", "right_elbow", up},
      {"left_elbow_flexion", "left_wrist", forward},
      {"right_elbow_flexion", "right_wrist", forward},
      {"left_clavicle_elevation", "left_shoulder", up},
      {"right_clavicle_elevation", "right_shoulder", up},
      {"left_clavicle_protraction", "left_shoulder", forward},
      {"left_wrist_flexion", "left_hand_end", -left},  // palm faces the thigh at rest
      {"right_wrist_flexion", "right_hand_end", left},
      {"left_wrist_radial_deviation", "left_hand_end", forward},  // thumb forward
      {"left_hip_flexion", "left_knee", forward},
      {"right_hip_flexion", "right_knee", forward},
      {"left_hip_abduction", "left_knee", left},
      {"right_hip_abduction", "right_knee", -left},
      {"left_knee_flexion", "left_ankle", -forward},
      {"right_knee_flexion", "right_ankle", -forward},
      {"left_ankle_dorsiflexion", "left_toe", up},
      {"right_ankle_dorsiflexion", "right_toe", up},
      {"spine_lower_flexion", "neck", forward},
      {"spine_upper_flexion", "neck", forward},
      {"spine_lower_bend_left", "neck", left},
      {"neck_flexion", "head_top", forward},
      {"neck_bend_left", "head_top", left},
      {"left_hip_internal_rotation", "left_toe", -left},  // toes turn in
      {"right_hip_internal_rotation", "right_toe", left},
  };
  for (const Case& c : cases) {
    const Eigen::Vector3d moved = Displacement(c.dof, 10, c.joint);
    EXPECT_GT(moved.dot(c.direction), 1e-4)
        << c.dof << " moves " << c.joint << " by " << moved.transpose();
  }
  // Twists turn the segment's own front (+x) toward the subject's left.
  for (const char* dof : {"neck_twist_left", "spine_upper_twist_left", "spine_lower_twist_left"}) {
    Displacement(dof, 10, "neck");
    const int joint =
        skeleton.FindJoint(std::string(dof).substr(0, std::string(dof).find("_twist")));
    const Eigen::Vector3d front = kinematics.world_from_joint(joint).linear() * forward;
    EXPECT_GT(front.y(), 0.1) << dof;
  }
}

TEST_F(SkeletonTest, LeftAndRightMirror) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  PoseVector pose = PoseVector::Zero();
  for (const JointSpec& j : skeleton.joints()) {
    if (j.side != Side::kLeft) continue;
    const std::string right = "right_" + j.name.substr(5);
    const JointSpec& r = skeleton.joint(skeleton.FindJoint(right));
    for (size_t k = 0; k < j.dofs.size(); ++k)
      pose[j.first_dof + k] = pose[r.first_dof + k] = u(rng);
  }
  kinematics.Evaluate(pose, BoneScaleVector::Zero());
  for (const JointSpec& j : skeleton.joints()) {
    if (j.side != Side::kLeft) continue;
    const Eigen::Vector3d l = Position(j.name), r = Position("right_" + j.name.substr(5));
    EXPECT_LT((Eigen::Vector3d(l.x(), -l.y(), l.z()) - r).norm(), 1e-12) << j.name;
  }
}

TEST_F(SkeletonTest, TPoseHoldsTheArmsLevel) {
  kinematics.Evaluate(skeleton.TPose(), BoneScaleVector::Zero());
  for (const char* side : {"left_", "right_"}) {
    const std::string s = side;
    EXPECT_NEAR(Position(s + "hand_end").z(), Position(s + "shoulder").z(), 1e-9) << side;
  }
}

TEST_F(SkeletonTest, BoneScalesStretchTheirSegments) {
  BoneScaleVector alpha = BoneScaleVector::Zero();
  alpha[0] = 0.1;
  kinematics.Evaluate(PoseVector::Zero(), alpha);
  EXPECT_NEAR(Position("head_top").z(),
              1.1 * rest.joint_positions[skeleton.FindJoint("head_top")].z(), 1e-12);
  alpha.setZero();
  alpha[7] = 0.2;  // shin
  kinematics.Evaluate(PoseVector::Zero(), alpha);
  const double shin = (Position("left_knee") - Position("left_ankle")).norm();
  const double rest_shin = (rest.joint_positions[skeleton.FindJoint("left_knee")] -
                            rest.joint_positions[skeleton.FindJoint("left_ankle")])
                               .norm();
  EXPECT_NEAR(shin, 1.2 * rest_shin, 1e-12);
}

TEST_F(SkeletonTest, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    PoseVector pose;
    for (int i = 0; i < kNumPoseDofs; ++i) pose[i] = 0.6 * u(rng);
    pose = skeleton.Clamp(pose);
    BoneScaleVector alpha;
    for (int i = 0; i < kNumBoneScales; ++i) alpha[i] = 0.1 * u(rng);
    kinematics.Evaluate(pose, alpha);
    std::vector<Eigen::Matrix<double, 3, kNumPoseDofs>> d_pose(skeleton.num_joints());
    std::vector<Eigen::Matrix<double, 3, kNumBoneScales>> d_alpha(skeleton.num_joints());
    for (int j = 0; j < skeleton.num_joints(); ++j)
      kinematics.JointJacobians(j, &d_pose[j], &d_alpha[j]);
    // Central differences of every joint position, one parameter at a time.
    const double h = 1e-6;
    auto expect_columns = [&](int count, auto evaluate_at, auto analytic, const std::string& what) {
      for (int k = 0; k < count; ++k) {
        std::vector<Eigen::Vector3d> plus(skeleton.num_joints());
        evaluate_at(k, h);
        for (int j = 0; j < skeleton.num_joints(); ++j) plus[j] = kinematics.JointPosition(j);
        evaluate_at(k, -h);
        for (int j = 0; j < skeleton.num_joints(); ++j) {
          const Eigen::Vector3d numeric = (plus[j] - kinematics.JointPosition(j)) / (2 * h);
          EXPECT_LT((analytic(j, k) - numeric).norm(), 1e-7)
              << skeleton.joint(j).name << " / " << what << " " << k;
        }
      }
    };
    expect_columns(
        kNumPoseDofs,
        [&](int k, double d) {
          PoseVector q = pose;
          q[k] += d;
          kinematics.Evaluate(q, alpha);
        },
        [&](int j, int k) { return Eigen::Vector3d(d_pose[j].col(k)); }, "theta");
    expect_columns(
        kNumBoneScales,
        [&](int k, double d) {
          BoneScaleVector a = alpha;
          a[k] += d;
          kinematics.Evaluate(pose, a);
        },
        [&](int j, int k) { return Eigen::Vector3d(d_alpha[j].col(k)); }, "alpha");
  }
}

}  // namespace
}  // namespace d3p

namespace d3p {
namespace {

TEST(SkeletonMirror, MirroredPosePlacesMirroredJoints) {
  const Skeleton& s = Skeleton::Default();
  const SkeletonRest rest = SkeletonRest::Proportional(s);
  std::mt19937 rng(4);
  PoseVector pose;
  for (int i = 0; i < kNumPoseDofs; ++i)
    pose[i] = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
  pose = s.Clamp(pose);
  const PoseVector mirrored = s.MirrorPose(pose);
  EXPECT_LT((s.MirrorPose(mirrored) - pose).norm(), 1e-15);
  SkeletonKinematics a(s, rest), b(s, rest);
  a.Evaluate(pose, BoneScaleVector::Zero());
  b.Evaluate(mirrored, BoneScaleVector::Zero());
  for (int j = 0; j < s.num_joints(); ++j) {
    std::string name = s.joint(j).name;
    if (name.starts_with("left_"))
      name = "right_" + name.substr(5);
    else if (name.starts_with("right_"))
      name = "left_" + name.substr(6);
    const Eigen::Vector3d p = a.JointPosition(j), q = b.JointPosition(s.FindJoint(name));
    EXPECT_LT((Eigen::Vector3d(p.x(), -p.y(), p.z()) - q).norm(), 1e-12) << s.joint(j).name;
  }
}

}  // namespace
}  // namespace d3p
