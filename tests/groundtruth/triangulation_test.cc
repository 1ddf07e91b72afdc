#include "groundtruth/triangulation.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/rigid3.h"
#include "simulation/studio.h"

namespace d3p {
namespace {

Eigen::Vector3d CourtPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-1.25, 1.25), z(0.05, 1.9);
  return {xy(rng), xy(rng), z(rng)};
}

std::vector<ViewRay> ExactRays(const Triangulator& t, const Eigen::Vector3d& x, double sigma = 1) {
  std::vector<ViewRay> rays;
  for (int v = 0; v < t.num_views(); ++v) rays.push_back(t.Ray(v, t.Project(v, x), sigma));
  return rays;
}

TEST(Triangulation, RecoversPointsExactlyThroughTheDistortion) {
  const Triangulator t(simulation::StudioCameras());
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d x = CourtPoint(rng);
    const std::vector<ViewRay> rays = ExactRays(t, x);
    const TriangulatedPoint linear = t.Linear(rays), refined = t.Triangulate(rays);
    ASSERT_TRUE(refined.ok()) << TriangulationStatusName(refined.status);
    EXPECT_LT((linear.point - x).norm(), 1e-8);
    EXPECT_LT((refined.point - x).norm(), 1e-10);
    // Any two of the four views suffice.
    const ViewRay pair[2] = {rays[trial % 4], rays[(trial + 1 + trial / 4 % 3) % 4]};
    EXPECT_LT((t.Triangulate(pair).point - x).norm(), 1e-9);
  }
}

// Under Gaussian pixel noise the refined points are better than the DLT's and
// their covariance is calibrated: the mean squared Mahalanobis distance to the
// truth is 3 (one per axis).
TEST(Triangulation, RefinementBeatsTheDltAndItsCovarianceIsCalibrated) {
  const Triangulator t(simulation::StudioCameras());
  std::mt19937 rng(2);
  std::normal_distribution<double> gauss(0, 1);
  const double sigma = 2.0;
  double linear_error = 0, refined_error = 0, mahalanobis = 0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Vector3d x = CourtPoint(rng);
    std::vector<ViewRay> rays;
    for (int v = 0; v < t.num_views(); ++v)
      rays.push_back(
          t.Ray(v, t.Project(v, x) + sigma * Eigen::Vector2d(gauss(rng), gauss(rng)), sigma));
    const TriangulatedPoint linear = t.Linear(rays), refined = t.Triangulate(rays);
    ASSERT_TRUE(refined.ok());
    linear_error += (linear.point - x).squaredNorm();
    refined_error += (refined.point - x).squaredNorm();
    mahalanobis += (refined.point - x).dot(refined.covariance.inverse() * (refined.point - x));
  }
  EXPECT_LE(refined_error, linear_error);
  EXPECT_NEAR(mahalanobis / trials, 3.0, 0.25);
  RecordProperty("rms_mm_linear", std::to_string(1000 * std::sqrt(linear_error / trials)));
  RecordProperty("rms_mm_refined", std::to_string(1000 * std::sqrt(refined_error / trials)));
}

Camera PinholeAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                 const std::string& name) {
  Camera c;
  c.name = name;
  c.width = 1280;
  c.height = 960;
  c.fx = c.fy = 1000;
  c.cx = 639.5;
  c.cy = 479.5;
  c.cam_from_world = CamFromWorldLookingAt(centre, target);
  return c;
}

TEST(Triangulation, ReportsNearlyParallelRays) {
  // Two cameras 1 mm apart seeing a point 3 m away: the rays meet at 0.02°.
  const Triangulator t(
      {PinholeAt({0, 0, 1}, {3, 0, 1}, "a"), PinholeAt({0, 0.001, 1}, {3, 0, 1}, "b")});
  const std::vector<ViewRay> rays = ExactRays(t, {3, 0.2, 1.1});
  const TriangulatedPoint p = t.Triangulate(rays);
  EXPECT_EQ(p.status, TriangulationStatus::kNearParallel);
  EXPECT_LT(p.max_ray_angle_deg, 0.05);
  EXPECT_EQ(t.Linear(rays).status, TriangulationStatus::kNearParallel);
}

TEST(Triangulation, ReportsAPointBehindTheCameras) {
  // Side by side, both looking along +x; the detections' rays, extended
  // backwards, meet 3 m behind them: the DLT finds that point, and it is reported.
  const Triangulator t(
      {PinholeAt({0, 0, 1}, {3, 0, 1}, "a"), PinholeAt({0, 1, 1}, {3, 1, 1}, "b")});
  const Eigen::Vector3d behind(-3, 0.5, 1.2);
  std::vector<ViewRay> rays;
  for (int v = 0; v < 2; ++v) {
    const Eigen::Vector3d pc = t.camera(v).cam_from_world * behind;
    rays.push_back(t.Ray(v, ProjectCameraPoint(t.camera(v), pc), 1));
  }
  EXPECT_EQ(t.Linear(rays).status, TriangulationStatus::kBehindCamera);
  EXPECT_EQ(t.Triangulate(rays).status, TriangulationStatus::kBehindCamera);
}

TEST(Triangulation, NeedsTwoViews) {
  const Triangulator t(simulation::StudioCameras());
  const std::vector<ViewRay> one = {t.Ray(0, {800, 600}, 1)};
  EXPECT_EQ(t.Triangulate(one).status, TriangulationStatus::kTooFewViews);
  EXPECT_EQ(t.Triangulate({}).status, TriangulationStatus::kTooFewViews);
}

TEST(Triangulation, OptionsAreChecked) {
  TriangulationOptions o;
  std::string why;
  EXPECT_TRUE(o.Check(&why));
  o.min_ray_angle_deg = 95;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("min_ray_angle_deg"), std::string::npos);
  EXPECT_THROW(Triangulator(simulation::StudioCameras(), o), Error);
}

}  // namespace
}  // namespace d3p
