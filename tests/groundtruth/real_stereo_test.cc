// Real data: OpenCV's 13 stereo chessboard pairs (9×6 inner corners, 25 mm
// squares). The pair is calibrated with OpenCV, and every corner is
// triangulated by d3p from its two detections: the board's squares must come
// out 25 mm, and the points must match OpenCV's own triangulation.

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/rigid3.h"
#include "groundtruth/cross_validation.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

namespace fs = std::filesystem;

Camera FromOpenCv(const std::string& name, const cv::Mat& k, const cv::Mat& d, const cv::Mat& r,
                  const cv::Mat& t) {
  Camera c;
  c.name = name;
  c.width = 640;
  c.height = 480;
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  Eigen::VectorXd coefficients(5);
  for (int i = 0; i < 5; ++i) coefficients[i] = d.at<double>(i);
  c.SetDistortion(coefficients);
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = r.at<double>(i, j);
  }
  c.cam_from_world = Rigid3d::FromMatrix(
      rotation, Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
  return c;
}

TEST(RealStereo, ChessboardSquaresTriangulateTo25Millimetres) {
  const auto data = test::DataDir();
  const fs::path dir = data ? *data / "opencv_stereo/opencv_samples_data" : "";
  if (!data || !fs::exists(dir / "left01.jpg"))
    GTEST_SKIP() << "needs OpenCV's stereo sample images in " << dir;
  const cv::Size board(9, 6);
  const double square = 0.025;
  std::vector<cv::Point3f> grid;
  for (int y = 0; y < board.height; ++y) {
    for (int x = 0; x < board.width; ++x)
      grid.emplace_back(static_cast<float>(x * square), static_cast<float>(y * square), 0.f);
  }
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> left, right;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%02d.jpg", i);
    const cv::Mat l =
        cv::imread((dir / ("left" + std::string(name))).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat r =
        cv::imread((dir / ("right" + std::string(name))).string(), cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) continue;  // there is no pair 10
    std::vector<cv::Point2f> cl, cr;
    if (!cv::findChessboardCorners(l, board, cl) || !cv::findChessboardCorners(r, board, cr))
      continue;
    const cv::TermCriteria stop(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.01);
    cv::cornerSubPix(l, cl, {11, 11}, {-1, -1}, stop);
    cv::cornerSubPix(r, cr, {11, 11}, {-1, -1}, stop);
    objects.push_back(grid);
    left.push_back(cl);
    right.push_back(cr);
  }
  ASSERT_GE(left.size(), 10u);
  cv::Mat k1, d1, k2, d2, r, t, e, f;
  std::vector<cv::Mat> rv, tv;
  cv::calibrateCamera(objects, left, {640, 480}, k1, d1, rv, tv);
  cv::calibrateCamera(objects, right, {640, 480}, k2, d2, rv, tv);
  const double rms = cv::stereoCalibrate(objects, left, right, k1, d1, k2, d2, {640, 480}, r, t, e,
                                         f, cv::CALIB_USE_INTRINSIC_GUESS);
  EXPECT_LT(rms, 1.0);
  const Triangulator triangulator(
      {FromOpenCv("left", k1, d1, cv::Mat::eye(3, 3, CV_64F), cv::Mat::zeros(3, 1, CV_64F)),
       FromOpenCv("right", k2, d2, r, t)});
  const CrossValidator validator(triangulator);
  // OpenCV's triangulation of the same detections, on undistorted normalised points.
  cv::Mat p1 = cv::Mat::eye(3, 4, CV_64F), p2(3, 4, CV_64F);
  r.copyTo(p2(cv::Rect(0, 0, 3, 3)));
  t.copyTo(p2(cv::Rect(3, 0, 1, 3)));
  double sum = 0, sum2 = 0, cv_sum = 0, cv_sum2 = 0, worst_vs_opencv = 0;
  int squares = 0;
  for (size_t view = 0; view < left.size(); ++view) {
    std::vector<cv::Point2f> nl, nr;
    cv::undistortPoints(left[view], nl, k1, d1);
    cv::undistortPoints(right[view], nr, k2, d2);
    cv::Mat homogeneous;
    cv::triangulatePoints(p1, p2, nl, nr, homogeneous);
    std::vector<Eigen::Vector3d> points, opencv_points;
    for (int c = 0; c < board.area(); ++c) {
      const ViewRay rays[2] = {triangulator.Ray(0, {left[view][c].x, left[view][c].y}, 0.5),
                               triangulator.Ray(1, {right[view][c].x, right[view][c].y}, 0.5)};
      const JointEstimate j = validator.Estimate(rays, std::nullopt);
      ASSERT_EQ(j.status, JointStatus::kAllViews) << "view " << view << " corner " << c;
      points.push_back(j.point);
      const Eigen::Vector3d opencv(homogeneous.at<float>(0, c) / homogeneous.at<float>(3, c),
                                   homogeneous.at<float>(1, c) / homogeneous.at<float>(3, c),
                                   homogeneous.at<float>(2, c) / homogeneous.at<float>(3, c));
      worst_vs_opencv = std::max(worst_vs_opencv, (j.point - opencv).norm());
      opencv_points.push_back(opencv);
    }
    for (int y = 0; y < board.height; ++y) {
      for (int x = 0; x + 1 < board.width; ++x) {
        const int a = y * board.width + x;
        const double d = (points[a + 1] - points[a]).norm(),
                     dc = (opencv_points[a + 1] - opencv_points[a]).norm();
        sum += d;
        sum2 += d * d;
        cv_sum += dc;
        cv_sum2 += dc * dc;
        ++squares;
      }
    }
  }
  const double mean = sum / squares, sd = std::sqrt(sum2 / squares - mean * mean);
  const double cv_mean = cv_sum / squares, cv_sd = std::sqrt(cv_sum2 / squares - cv_mean * cv_mean);
  std::printf(
      "%zu stereo pairs (stereo RMS %.3f px): %d squares %.3f mm ± %.3f mm (cv::triangulatePoints: "
      "%.3f ± %.3f mm); largest difference %.3f mm\n",
      left.size(), rms, squares, 1000 * mean, 1000 * sd, 1000 * cv_mean, 1000 * cv_sd,
      1000 * worst_vs_opencv);
  EXPECT_NEAR(mean, square, 0.0002);  // 0.2 mm
  EXPECT_LT(sd, 0.001);
  EXPECT_LE(
      sd, cv_sd * 1.05);  // as consistent as OpenCV's linear triangulation (0.510 against 0.501 mm)
  EXPECT_LT(worst_vs_opencv, 0.002);  // refined against OpenCV's linear solution: within 2 mm
}

}  // namespace
}  // namespace d3p
