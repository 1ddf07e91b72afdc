#include "body/bvh_retarget.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/error.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180;

class BvhRetargetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = test::DataDir();
    if (!data || !fs::exists(*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh"))
      GTEST_SKIP() << "shared CMU clips absent";
    dir_ = *data / "cmu_mocap";
  }
  const Skeleton& skeleton = Skeleton::Default();
  SkeletonRest rest = SkeletonRest::Proportional(skeleton);
  fs::path dir_;
};

// CMU 02_01 is a walk: the pelvis travels, both knees bend in turn, the fit
// follows the mocap bone directions closely.
void ExpectWalk(const RetargetedMotion& m, const Skeleton& skeleton, double max_rms_m) {
  ASSERT_GT(m.poses.size(), 20u);
  const int left_knee = skeleton.FindDof("left_knee_flexion"),
            right_knee = skeleton.FindDof("right_knee_flexion");
  double max_left = 0, max_right = 0, worst = 0;
  for (size_t i = 0; i < m.poses.size(); ++i) {
    max_left = std::max(max_left, m.poses[i][left_knee]);
    max_right = std::max(max_right, m.poses[i][right_knee]);
    worst = std::max(worst, m.rms_error_m[i]);
  }
  EXPECT_GT(max_left, 35 * kDeg);
  EXPECT_GT(max_right, 35 * kDeg);
  // The arms swing: shoulder flexion ranges over more than 15° in each arm.
  for (const char* dof : {"left_shoulder_flexion", "right_shoulder_flexion"}) {
    double lo = 1e9, hi = -1e9;
    for (const PoseVector& p : m.poses) {
      lo = std::min(lo, p[skeleton.FindDof(dof)]);
      hi = std::max(hi, p[skeleton.FindDof(dof)]);
    }
    EXPECT_GT(hi - lo, 15 * kDeg) << dof;
  }
  EXPECT_LT(worst, max_rms_m);
  const Eigen::Vector3d travel = m.poses.back().head<3>() - m.poses.front().head<3>();
  EXPECT_GT(travel.head<2>().norm(), 1.0);  // walked more than a metre
  EXPECT_LT(std::abs(travel.z()), 0.15);    // on level ground
  for (const PoseVector& p : m.poses) EXPECT_EQ(skeleton.Clamp(p), p);
}

TEST_F(BvhRetargetTest, CmuWalkOnTheCgspeedSkeleton) {
  const BvhMotion motion = ReadBvh(dir_ / "cmu_mb_skeleton/02_01.bvh");
  BvhRetargetOptions options;
  options.frame_step = 4;
  const RetargetedMotion m = RetargetBvh(motion, CmuCgspeedJointMap(), skeleton, rest, options);
  EXPECT_NEAR(m.frame_time, 4 * motion.frame_time, 1e-12);
  ExpectWalk(m, skeleton, 0.035);
}

TEST_F(BvhRetargetTest, TheSameWalkOnTheCcRig) {
  if (!fs::exists(dir_ / "cc_rig_iclone/002_01.bvh")) GTEST_SKIP() << "002_01.bvh absent";
  const BvhMotion motion = ReadBvh(dir_ / "cc_rig_iclone/002_01.bvh");
  BvhRetargetOptions options;
  options.frame_step = 2;
  options.first_frame = 1;  // frame 0 is the prepended T-pose
  ExpectWalk(RetargetBvh(motion, CcBaseJointMap(), skeleton, rest, options), skeleton, 0.035);
}

TEST_F(BvhRetargetTest, SparseFramesMatchDenseOnes) {
  // Keeping every 68th frame gives the poses that every 4th frame gives there.
  const BvhMotion motion = ReadBvh(dir_ / "cmu_mb_skeleton/02_01.bvh");
  BvhRetargetOptions dense, sparse;
  dense.frame_step = 4;
  sparse.frame_step = 68;
  const RetargetedMotion a = RetargetBvh(motion, CmuCgspeedJointMap(), skeleton, rest, dense);
  const RetargetedMotion b = RetargetBvh(motion, CmuCgspeedJointMap(), skeleton, rest, sparse);
  ASSERT_EQ(b.frames.size(), 6u);
  for (size_t i = 0; i < b.frames.size(); ++i) {
    ASSERT_EQ(a.frames[17 * i], b.frames[i]);
    EXPECT_LT((a.poses[17 * i] - b.poses[i]).cwiseAbs().maxCoeff(), 1e-6)
        << "frame " << b.frames[i];
  }
}

TEST_F(BvhRetargetTest, MissingJointsAreNamed) {
  const BvhMotion motion = ReadBvh(dir_ / "cmu_mb_skeleton/02_01.bvh");
  BvhRetargetOptions late;
  late.first_frame = motion.num_frames();
  EXPECT_THROW(RetargetBvh(motion, CmuCgspeedJointMap(), skeleton, rest, late), Error);
  try {
    RetargetBvh(motion, CcBaseJointMap(), skeleton, rest);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CC_Base"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace d3p
