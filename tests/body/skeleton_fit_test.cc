#include "body/skeleton_fit.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace d3p {
namespace {

class SkeletonFitTest : public ::testing::Test {
 protected:
  const Skeleton& skeleton = Skeleton::Default();
  SkeletonRest rest = SkeletonRest::Proportional(skeleton);
  SkeletonKinematics kinematics{skeleton, rest};

  PoseVector RandomPose(std::mt19937& rng, double spread) {
    std::uniform_real_distribution<double> u(-1, 1);
    PoseVector pose;
    for (int k = 0; k < kNumPoseDofs; ++k) pose[k] = spread * u(rng);
    // Keep every joint within the middle 40% of its range: the truth is an
    // interior point, and near enough to the rest pose that a fit started there
    // finds it (from far away, local minima exist, e.g. an arm flexed 160°).
    for (int k = kNumRootDofs; k < kNumPoseDofs; ++k) {
      const double mid = 0.5 * (skeleton.lower()[k] + skeleton.upper()[k]);
      const double half = 0.5 * (skeleton.upper()[k] - skeleton.lower()[k]);
      pose[k] = mid + 0.4 * half * u(rng);
    }
    return pose;
  }
  std::vector<Eigen::Vector3d> Positions(const PoseVector& pose) {
    kinematics.Evaluate(pose, BoneScaleVector::Zero());
    std::vector<Eigen::Vector3d> p;
    for (int j = 0; j < skeleton.num_joints(); ++j) p.push_back(kinematics.JointPosition(j));
    return p;
  }
};

TEST_F(SkeletonFitTest, RecoversTheJointPositionsOfRandomPoses) {
  std::mt19937 rng(17);
  const std::vector<double> weights(skeleton.num_joints(), 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const PoseVector truth = RandomPose(rng, 0.3);
    const auto targets = Positions(truth);
    PoseVector pose = PoseVector::Zero();
    const SkeletonFitSummary summary =
        FitPoseToJointPositions(&kinematics, targets, weights, BoneScaleVector::Zero(), &pose);
    EXPECT_EQ(summary.termination, Termination::kConvergence) << summary.BriefReport();
    EXPECT_LT(summary.rms_error_m, 1e-4) << "trial " << trial << ": " << summary.BriefReport();
    for (int k = kNumRootDofs; k < kNumPoseDofs; ++k) {
      EXPECT_GE(pose[k], skeleton.lower()[k] - 1e-12);
      EXPECT_LE(pose[k], skeleton.upper()[k] + 1e-12);
    }
  }
}

TEST_F(SkeletonFitTest, StopsAtTheLimits) {
  // A shin bent forward past the straight leg (knee hyperextension) cannot be
  // reached: the fit leaves the knee straight, at its lower limit.
  PoseVector bent = PoseVector::Zero();
  const int knee = skeleton.FindDof("left_knee_flexion");
  bent[knee] = -0.5;  // outside [0, 135°]: positions computed without clamping
  kinematics.Evaluate(bent, BoneScaleVector::Zero());
  std::vector<Eigen::Vector3d> targets;
  for (int j = 0; j < skeleton.num_joints(); ++j) targets.push_back(kinematics.JointPosition(j));
  PoseVector pose = PoseVector::Zero();
  const auto summary =
      FitPoseToJointPositions(&kinematics, targets, std::vector<double>(skeleton.num_joints(), 1.0),
                              BoneScaleVector::Zero(), &pose);
  EXPECT_NEAR(pose[knee], 0.0, 1e-9) << summary.BriefReport();
  EXPECT_GT(summary.rms_error_m, 1e-3);
  // Without limits the fit reaches the hyperextended knee; with the root fixed it stays put.
  SkeletonFitOptions free;
  free.respect_limits = false;
  free.fix_root = true;
  pose = PoseVector::Zero();
  pose[0] = 0.01;  // a given root offset that must not change
  bent[0] = 0.01;
  kinematics.Evaluate(bent, BoneScaleVector::Zero());
  for (int j = 0; j < skeleton.num_joints(); ++j) targets[j] = kinematics.JointPosition(j);
  const auto unlimited =
      FitPoseToJointPositions(&kinematics, targets, std::vector<double>(skeleton.num_joints(), 1.0),
                              BoneScaleVector::Zero(), &pose, free);
  EXPECT_NEAR(pose[knee], -0.5, 1e-4) << unlimited.BriefReport();
  EXPECT_EQ(pose[0], 0.01);
  EXPECT_TRUE(pose.segment<5>(1).isZero(0));
}

TEST_F(SkeletonFitTest, ZeroWeightsIgnoreJointsAndOptionsAreChecked) {
  std::mt19937 rng(3);
  const PoseVector truth = RandomPose(rng, 0.2);
  auto targets = Positions(truth);
  std::vector<double> weights(skeleton.num_joints(), 1.0);
  const int wrist = skeleton.FindJoint("left_wrist");
  targets[wrist] += Eigen::Vector3d(5, 5, 5);  // a wild outlier, ignored
  weights[wrist] = 0;
  PoseVector pose = PoseVector::Zero();
  const auto summary =
      FitPoseToJointPositions(&kinematics, targets, weights, BoneScaleVector::Zero(), &pose);
  EXPECT_LT(summary.rms_error_m, 2e-3) << summary.BriefReport();
  SkeletonFitOptions bad;
  bad.max_iterations = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_FALSE(why.empty());
}

}  // namespace
}  // namespace d3p
