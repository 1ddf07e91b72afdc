// The exact cases of the 18 px rule: four views consistent, three, the
// previous-frame fallback, and its generalisation to two and to six cameras.

#include "groundtruth/cross_validation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "simulation/studio.h"

namespace d3p {
namespace {

constexpr ViewMask kAll4 = 0b1111;

class CrossValidation : public ::testing::Test {
 protected:
  CrossValidation() : triangulator_(simulation::StudioCameras()), validator_(triangulator_) {}

  // The exact detection of x in every view, view v moved by `shift` pixels.
  std::vector<ViewRay> Detections(const Eigen::Vector3d& x,
                                  std::vector<std::pair<int, Eigen::Vector2d>> shifts = {}) const {
    std::vector<ViewRay> rays;
    for (int v = 0; v < triangulator_.num_views(); ++v) {
      Eigen::Vector2d u = triangulator_.Project(v, x);
      for (const auto& [view, shift] : shifts) {
        if (view == v) u += shift;
      }
      rays.push_back(triangulator_.Ray(v, u, 2.0));
    }
    return rays;
  }

  const Eigen::Vector3d x_{0.3, -0.2, 1.2};
  Triangulator triangulator_;
  CrossValidator validator_;
};

TEST_F(CrossValidation, FourConsistentViewsAreAllUsed) {
  const JointEstimate j = validator_.Estimate(Detections(x_, {{1, {3, -2}}}), std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kAllViews);
  EXPECT_EQ(j.views_used, kAll4);
  EXPECT_LT((j.point - x_).norm(), 0.01);
  for (double e : j.reprojection_error_px) EXPECT_LT(e, 5);
}

TEST_F(CrossValidation, AViewWithinTheThresholdStaysIn) {
  // 17 px off in one view: within 18 px of the other pairs' reprojections.
  const JointEstimate j = validator_.Estimate(Detections(x_, {{2, {17, 0}}}), std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kAllViews);
  EXPECT_EQ(j.views_used, kAll4);
}

TEST_F(CrossValidation, ThreeConsistentViewsLeaveTheFourthOut) {
  // 60 px off: no pair with view 2 reprojects within 18 px of both others.
  const JointEstimate j = validator_.Estimate(Detections(x_, {{2, {60, 0}}}), std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kSubset);
  EXPECT_EQ(j.views_used, 0b1011u);
  EXPECT_LT((j.point - x_).norm(), 1e-9);
  EXPECT_NEAR(j.reprojection_error_px[2], 60, 1e-6);
  // The threshold is an option: at 70 px the same view agrees.
  CrossValidationOptions wide;
  wide.threshold_px = 70;
  EXPECT_EQ(CrossValidator(triangulator_, wide)
                .Estimate(Detections(x_, {{2, {60, 0}}}), std::nullopt)
                .status,
            JointStatus::kAllViews);
}

TEST_F(CrossValidation, ThePairRuleLetsAModerateErrorThrough) {
  // As the paper states it: 30 px off in view 2, the pair (2, k) puts the
  // point where the other two views reproject within 18 px, so all four
  // count as consistent; the final point spreads the error over the views.
  const JointEstimate j = validator_.Estimate(Detections(x_, {{2, {30, 0}}}), std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kAllViews);
  for (double e : j.reprojection_error_px) EXPECT_LE(e, 18);
}

TEST_F(CrossValidation, AMissedDetectionLeavesASubset) {
  std::vector<ViewRay> rays = Detections(x_);
  rays.erase(rays.begin() + 3);
  const JointEstimate j = validator_.Estimate(rays, std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kSubset);
  EXPECT_EQ(j.views_used, 0b0111u);
  EXPECT_EQ(j.views_detected, 0b0111u);
  EXPECT_TRUE(std::isnan(j.reprojection_error_px[3]));
}

TEST_F(CrossValidation, OnlyAPairAgreesSoThePreviousFrameDecides) {
  // Views 2 and 3 each far off, in different directions: no three agree.
  const std::vector<ViewRay> rays = Detections(x_, {{2, {60, 0}}, {3, {0, -70}}});
  CrossValidationOptions no_lone_pairs;
  no_lone_pairs.two_views = false;
  const CrossValidator validator(triangulator_, no_lone_pairs);
  EXPECT_EQ(validator.Estimate(rays, std::nullopt).status, JointStatus::kMissing);
  const JointEstimate j = validator.Estimate(rays, x_ + Eigen::Vector3d(0.02, 0, 0));
  EXPECT_EQ(j.status, JointStatus::kPreviousFrame);
  EXPECT_EQ(j.views_used, 0b0011u);
  EXPECT_LT((j.point - x_).norm(), 1e-9);
  // A previous joint further than max_previous_distance_m does not vouch for any pair.
  EXPECT_EQ(validator.Estimate(rays, x_ + Eigen::Vector3d(0.5, 0, 0)).status,
            JointStatus::kMissing);
}

// A joint that two views see well while the other two are below the
// confidence gate (the nose of a subject facing two cameras): the lone pair
// is taken, with its own status; an earlier joint near it still decides first.
TEST_F(CrossValidation, ALonePairOfViewsGivesTwoViews) {
  std::vector<ViewRay> rays = Detections(x_, {{1, {2, -1}}});
  rays.resize(2);
  const JointEstimate j = validator_.Estimate(rays, std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kTwoViews);
  EXPECT_EQ(j.views_used, 0b0011u);
  EXPECT_LT((j.point - x_).norm(), 0.01);
  EXPECT_EQ(validator_.Estimate(rays, x_).status, JointStatus::kPreviousFrame);
  // An earlier joint that no pair lies near speaks against the pair.
  EXPECT_EQ(validator_.Estimate(rays, x_ + Eigen::Vector3d(0.5, 0, 0)).status,
            JointStatus::kMissing);
  CrossValidationOptions off;
  off.two_views = false;
  EXPECT_EQ(CrossValidator(triangulator_, off).Estimate(rays, std::nullopt).status,
            JointStatus::kMissing);
}

// Two pairs that agree within themselves but not with each other: nothing
// says which is the joint, so without a neighbouring frame it stays missing.
TEST_F(CrossValidation, TwoPairsThatDisagreeLeaveTheJointMissing) {
  const Eigen::Vector3d y = x_ + Eigen::Vector3d(0.5, 0.6, -0.3);
  std::vector<ViewRay> rays;
  for (int v = 0; v < 4; ++v)
    rays.push_back(triangulator_.Ray(v, triangulator_.Project(v, v < 2 ? x_ : y), 2.0));
  EXPECT_EQ(validator_.Estimate(rays, std::nullopt).status, JointStatus::kMissing);
}

TEST_F(CrossValidation, ThePairClosestToThePreviousFrameWins) {
  // Views 0, 1 see x; views 2, 3 see y: two consistent pairs, no triple.
  const Eigen::Vector3d y = x_ + Eigen::Vector3d(0.5, 0.6, -0.3);
  std::vector<ViewRay> rays;
  for (int v = 0; v < 4; ++v)
    rays.push_back(triangulator_.Ray(v, triangulator_.Project(v, v < 2 ? x_ : y), 2.0));
  const JointEstimate near_x = validator_.Estimate(rays, x_ + Eigen::Vector3d(0, 0, 0.05));
  EXPECT_EQ(near_x.status, JointStatus::kPreviousFrame);
  EXPECT_EQ(near_x.views_used, 0b0011u);
  const JointEstimate near_y = validator_.Estimate(rays, y + Eigen::Vector3d(0, 0, 0.05));
  EXPECT_EQ(near_y.status, JointStatus::kPreviousFrame);
  EXPECT_EQ(near_y.views_used, 0b1100u);
  EXPECT_LT((near_y.point - y).norm(), 1e-9);
}

TEST(CrossValidationN, TwoCamerasCannotCrossCheck) {
  const Triangulator t(simulation::StudioCameras({.num_cameras = 2}));
  const CrossValidator validator(t);
  const Eigen::Vector3d x(0.1, 0.2, 1.0);
  const std::vector<ViewRay> rays = {t.Ray(0, t.Project(0, x), 2), t.Ray(1, t.Project(1, x), 2)};
  const JointEstimate j = validator.Estimate(rays, std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kAllViews);
  EXPECT_EQ(j.views_used, 0b11u);
}

TEST(CrossValidationN, SixCamerasKeepTheLargestConsistentSet) {
  const Triangulator t(simulation::StudioCameras({.num_cameras = 6}));
  const CrossValidator validator(t);
  const Eigen::Vector3d x(-0.3, 0.4, 0.8);
  std::vector<ViewRay> rays;
  for (int v = 0; v < 6; ++v)
    rays.push_back(
        t.Ray(v, t.Project(v, x) + Eigen::Vector2d(v == 1 ? 80 : 0, v == 4 ? -90 : 0), 2));
  const JointEstimate j = validator.Estimate(rays, std::nullopt);
  EXPECT_EQ(j.status, JointStatus::kSubset);
  EXPECT_EQ(j.views_used, 0b101101u);
  EXPECT_EQ(j.num_views_used(), 4);
  EXPECT_LT((j.point - x).norm(), 1e-9);
}

TEST(CrossValidationN, TheBaselineUsesEveryViewUnchecked) {
  const Triangulator t(simulation::StudioCameras());
  const Eigen::Vector3d x(0, 0, 1);
  std::vector<ViewRay> rays;
  for (int v = 0; v < 4; ++v)
    rays.push_back(t.Ray(v, t.Project(v, x) + Eigen::Vector2d(v == 0 ? 100 : 0, 0), 2));
  const JointEstimate dlt = AllViewsDlt(t, rays);
  EXPECT_EQ(dlt.views_used, kAll4);
  EXPECT_GT((dlt.point - x).norm(), 0.01);  // the outlier pulls it
  EXPECT_LT((CrossValidator(t).Estimate(rays, std::nullopt).point - x).norm(), 1e-9);
}

TEST(CrossValidationN, StatusNamesRoundTrip) {
  for (int s = 0; s < kNumJointStatuses; ++s)
    EXPECT_EQ(ParseJointStatus(JointStatusName(static_cast<JointStatus>(s))),
              static_cast<JointStatus>(s));
  EXPECT_FALSE(ParseJointStatus("fine"));
}

}  // namespace
}  // namespace d3p
