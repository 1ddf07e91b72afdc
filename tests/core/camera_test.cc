#include "core/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "core/error.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

constexpr DistortionModel kModels[] = {DistortionModel::kNone, DistortionModel::kOpenCV4,
                                       DistortionModel::kOpenCV5, DistortionModel::kOpenCV8};

// cv::projectPoints on one point, with its Jacobian (rvec, tvec, f, c, dist).
Eigen::Vector2d CvProject(const Camera& c, const Eigen::Vector3d& p, cv::Mat* jacobian = nullptr) {
  const Eigen::Vector3d r = c.cam_from_world.AngleAxis();
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
  const Eigen::Vector3d& t = c.cam_from_world.translation;
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const cv::Mat k = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  cv::Mat dist(1, std::max(4, NumDistortionParams(c.model)), CV_64F, cv::Scalar(0));
  for (int i = 0; i < NumDistortionParams(c.model); ++i) dist.at<double>(i) = c.distortion[i];
  std::vector<cv::Point3d> points = {{p.x(), p.y(), p.z()}};
  std::vector<cv::Point2d> pixels;
  if (jacobian) {
    cv::projectPoints(points, rvec, tvec, k, dist, pixels, *jacobian);
  } else {
    cv::projectPoints(points, rvec, tvec, k, dist, pixels);
  }
  return {pixels[0].x, pixels[0].y};
}

TEST(Camera, ProjectionAgreesWithOpenCvProjectPoints) {
  std::mt19937 rng(1);
  double worst = 0;
  for (DistortionModel model : kModels) {
    for (int i = 0; i < 20; ++i) {
      const Camera camera = test::RandomCamera(rng, model, "cam");
      for (int j = 0; j < 50; ++j) {
        const Eigen::Vector3d p = test::RandomVisiblePoint(rng, camera);
        const double error = (ProjectWorldPoint(camera, p) - CvProject(camera, p)).norm();
        worst = std::max(worst, error);
        ASSERT_LT(error, 1e-9) << DistortionModelName(model);
      }
    }
  }
  RecordProperty("worst_difference_px", std::to_string(worst));
}

TEST(Camera, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(2);
  for (DistortionModel model : kModels) {
    for (int i = 0; i < 10; ++i) {
      const Camera camera = test::RandomCamera(rng, model, "cam");
      const Eigen::Vector3d p = test::RandomVisiblePoint(rng, camera);
      ProjectionJacobians j;
      ProjectWorldPoint(camera, p, &j);
      const double h = 1e-6;
      // Point.
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d pp = p, pm = p;
        pp[k] += h;
        pm[k] -= h;
        const Eigen::Vector2d numeric =
            (ProjectWorldPoint(camera, pp) - ProjectWorldPoint(camera, pm)) / (2 * h);
        EXPECT_LT((j.point.col(k) - numeric).norm(), 1e-4 * std::max(1.0, numeric.norm()));
      }
      // Pose: axis-angle then translation.
      const Eigen::Vector3d r = camera.cam_from_world.AngleAxis();
      for (int k = 0; k < 6; ++k) {
        Camera plus = camera, minus = camera;
        Eigen::Vector3d rp = r, rm = r, tp = camera.cam_from_world.translation, tm = tp;
        if (k < 3) {
          rp[k] += h;
          rm[k] -= h;
        } else {
          tp[k - 3] += h;
          tm[k - 3] -= h;
        }
        plus.cam_from_world = Rigid3d::FromAngleAxis(rp, tp);
        minus.cam_from_world = Rigid3d::FromAngleAxis(rm, tm);
        const Eigen::Vector2d numeric =
            (ProjectWorldPoint(plus, p) - ProjectWorldPoint(minus, p)) / (2 * h);
        EXPECT_LT((j.pose.col(k) - numeric).norm(), 1e-4 * std::max(1.0, numeric.norm()))
            << "pose " << k;
      }
      // Intrinsics: fx fy cx cy then distortion coefficients.
      for (int k = 0; k < camera.NumIntrinsics(); ++k) {
        Camera plus = camera, minus = camera;
        double* fields_plus[] = {&plus.fx, &plus.fy, &plus.cx, &plus.cy};
        double* fields_minus[] = {&minus.fx, &minus.fy, &minus.cx, &minus.cy};
        const double step = k < 4 ? 1e-4 : 1e-7;
        if (k < 4) {
          *fields_plus[k] += step;
          *fields_minus[k] -= step;
        } else {
          plus.distortion[k - 4] += step;
          minus.distortion[k - 4] -= step;
        }
        const Eigen::Vector2d numeric =
            (ProjectWorldPoint(plus, p) - ProjectWorldPoint(minus, p)) / (2 * step);
        EXPECT_LT((j.intrinsics.col(k) - numeric).norm(), 1e-5 * std::max(1.0, numeric.norm()))
            << DistortionModelName(model) << " intrinsic " << k;
      }
      for (int k = camera.NumIntrinsics(); k < kMaxIntrinsics; ++k)
        EXPECT_EQ(j.intrinsics.col(k).norm(), 0.0);
    }
  }
}

TEST(Camera, JacobiansAgreeWithOpenCv) {
  // OpenCV's Jacobian columns: rvec(3) tvec(3) fx fy cx cy dist(k1 k2 p1 p2 [k3 [k4 k5 k6]]).
  std::mt19937 rng(5);
  for (DistortionModel model :
       {DistortionModel::kOpenCV4, DistortionModel::kOpenCV5, DistortionModel::kOpenCV8}) {
    const Camera camera = test::RandomCamera(rng, model, "cam");
    const Eigen::Vector3d p = test::RandomVisiblePoint(rng, camera);
    ProjectionJacobians j;
    ProjectWorldPoint(camera, p, &j);
    cv::Mat cv_j;
    CvProject(camera, p, &cv_j);
    for (int row = 0; row < 2; ++row) {
      for (int k = 0; k < 6; ++k)
        EXPECT_NEAR(j.pose(row, k), cv_j.at<double>(row, k),
                    1e-6 * std::abs(cv_j.at<double>(row, k)) + 1e-6);
      for (int k = 0; k < camera.NumIntrinsics(); ++k) {
        EXPECT_NEAR(j.intrinsics(row, k), cv_j.at<double>(row, 6 + k),
                    1e-6 * std::abs(cv_j.at<double>(row, 6 + k)) + 1e-6);
      }
    }
  }
}

TEST(Camera, DistortionJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(4);
  const Camera camera = test::RandomCamera(rng, DistortionModel::kOpenCV8, "cam");
  const Eigen::Vector2d x(0.31, -0.22);
  Eigen::Matrix2d analytic;
  Distort(camera, x, &analytic);
  const double h = 1e-7;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    EXPECT_LT((analytic.col(k) - (Distort(camera, xp) - Distort(camera, xm)) / (2 * h)).norm(),
              1e-7);
  }
}

TEST(Camera, UnprojectInvertsProjection) {
  std::mt19937 rng(6);
  for (DistortionModel model : kModels) {
    for (int i = 0; i < 10; ++i) {
      const Camera camera = test::RandomCamera(rng, model, "cam");
      for (int j = 0; j < 30; ++j) {
        const Eigen::Vector3d p = test::RandomVisiblePoint(rng, camera);
        const Eigen::Vector2d pixel = ProjectWorldPoint(camera, p);
        const UnprojectResult r = UnprojectPixel(camera, pixel);
        ASSERT_TRUE(r.converged) << DistortionModelName(model) << " residual " << r.residual_px;
        EXPECT_LT(r.residual_px, 1e-9);
        // The ray from the camera centre passes through the point.
        const Eigen::Vector3d to_point = (p - r.origin_world).normalized();
        EXPECT_LT((to_point - r.ray_world).norm(), 1e-10);
        EXPECT_NEAR(r.ray_cam.norm(), 1.0, 1e-14);
      }
    }
  }
}

TEST(Camera, UnprojectReportsFailureWhereDistortionFolds) {
  // A lens whose radial polynomial turns back: far corners have no preimage.
  Camera camera;
  camera.width = 1000;
  camera.height = 1000;
  camera.fx = camera.fy = 500;
  camera.cx = camera.cy = 500;
  camera.SetDistortion(Eigen::Vector4d(-0.9, 0, 0, 0));
  // r·(1 − 0.9 r²) peaks at r = 1/√2.7: pixels farther out than its image
  // have only roots beyond the fold, which are not the ray that made them.
  const UnprojectResult r = UnprojectPixel(camera, Eigen::Vector2d(2500, 2500));
  EXPECT_FALSE(r.converged);
  const UnprojectResult inside = UnprojectPixel(camera, Eigen::Vector2d(600, 650));
  EXPECT_TRUE(inside.converged);
  EXPECT_LT(inside.normalized.norm(), 1 / std::sqrt(2.7));
  UnprojectOptions bad;
  bad.max_iterations = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_THROW(UnprojectPixel(camera, Eigen::Vector2d(1, 1), bad), Error);
}

TEST(Camera, CheckRejectsInvalidCameras) {
  std::mt19937 rng(8);
  const Camera good = test::RandomCamera(rng, DistortionModel::kOpenCV5, "cam");
  std::string why;
  EXPECT_TRUE(good.Check(&why)) << why;
  Camera c = good;
  c.fx = -1;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("fx"), std::string::npos);
  c = good;
  c.width = 0;
  EXPECT_FALSE(c.Check(&why));
  c = good;
  c.distortion[0] = NAN;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("k1"), std::string::npos);
  c = good;
  c.distortion[6] = 0.1;  // k5 on a 5-coefficient model
  EXPECT_FALSE(c.Check(&why));
  c = good;
  c.cam_from_world.rotation.coeffs() *= 2;
  EXPECT_FALSE(c.Check(&why));
  EXPECT_NE(why.find("unit norm"), std::string::npos);
  EXPECT_THROW(CheckCameraOrThrow(c, "x.json"), Error);
}

TEST(Camera, IsInFront) {
  std::mt19937 rng(9);
  const Camera camera = test::RandomCamera(rng, DistortionModel::kNone, "cam");
  const Eigen::Vector3d p = test::RandomVisiblePoint(rng, camera);
  EXPECT_TRUE(IsInFront(camera, p));
  const Eigen::Vector3d centre = camera.cam_from_world.InverseTranslation();
  EXPECT_FALSE(IsInFront(camera, centre - (p - centre)));
}

}  // namespace
}  // namespace d3p
