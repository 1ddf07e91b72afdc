// Projection with OPENCV8 distortion: d3p's analytic projection, with and
// without Jacobians, against cv::projectPoints on the same points in the same
// run. bench/run reports the ratios ("pairs": d3p vs its OpenCV baseline).

#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "bench/bench_main.h"
#include "core/camera.h"

namespace {

constexpr int kNumPoints = 1000;
constexpr unsigned kSeed = 2026;  // recorded in the benchmark context

struct Scene {
  d3p::Camera camera;
  std::vector<Eigen::Vector3d> points;
  std::vector<cv::Point3d> cv_points;
  cv::Mat rvec, tvec, k, dist;
};

const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    std::mt19937 rng(kSeed);
    std::uniform_real_distribution<double> u(-1, 1);
    d3p::Camera& c = s.camera;
    c.width = 1920;
    c.height = 1200;
    c.fx = 1400;
    c.fy = 1402;
    c.cx = 960.5;
    c.cy = 601.25;
    Eigen::VectorXd d(8);
    d << -0.28, 0.09, 1e-3, -5e-4, -0.015, 0.02, 0.004, 0.001;
    c.SetDistortion(d);
    c.cam_from_world = d3p::Rigid3d::FromAngleAxis({0.3, -1.1, 0.2}, {0.1, -0.4, 3.5});
    const d3p::Rigid3d world_from_cam = c.cam_from_world.Inverse();
    for (int i = 0; i < kNumPoints; ++i) {
      const Eigen::Vector3d p_cam(0.6 * u(rng), 0.4 * u(rng), 1.0);
      const Eigen::Vector3d p = world_from_cam * (p_cam * (2.5 + u(rng)));
      s.points.push_back(p);
      s.cv_points.emplace_back(p.x(), p.y(), p.z());
    }
    const Eigen::Vector3d r = c.cam_from_world.AngleAxis();
    s.rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
    const Eigen::Vector3d& t = c.cam_from_world.translation;
    s.tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
    s.k = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    s.dist = cv::Mat(1, 8, CV_64F);
    for (int i = 0; i < 8; ++i) s.dist.at<double>(i) = c.distortion[i];
    return s;
  }();
  return scene;
}

void BM_D3pProject(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<Eigen::Vector2d> pixels(kNumPoints);
  for (auto _ : state) {
    const d3p::CameraProjector projector(s.camera);  // per batch, as projectPoints does
    for (int i = 0; i < kNumPoints; ++i) pixels[i] = projector.Project(s.points[i]);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumPoints);
}

void BM_D3pProjectWithJacobians(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<Eigen::Vector2d> pixels(kNumPoints);
  std::vector<d3p::ProjectionJacobians> jacobians(kNumPoints);
  for (auto _ : state) {
    const d3p::CameraProjector projector(s.camera);
    for (int i = 0; i < kNumPoints; ++i) pixels[i] = projector.Project(s.points[i], &jacobians[i]);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::DoNotOptimize(jacobians.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumPoints);
}

void BM_CvProjectPoints(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<cv::Point2d> pixels;
  for (auto _ : state) {
    cv::projectPoints(s.cv_points, s.rvec, s.tvec, s.k, s.dist, pixels);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumPoints);
}

void BM_CvProjectPointsWithJacobians(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<cv::Point2d> pixels;
  cv::Mat jacobian;
  for (auto _ : state) {
    cv::projectPoints(s.cv_points, s.rvec, s.tvec, s.k, s.dist, pixels, jacobian);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::DoNotOptimize(jacobian.data);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumPoints);
}

BENCHMARK(BM_D3pProject);
BENCHMARK(BM_CvProjectPoints);
BENCHMARK(BM_D3pProjectWithJacobians);
BENCHMARK(BM_CvProjectPointsWithJacobians);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, std::to_string(kNumPoints) + " points",
                                   "BM_D3pProject:BM_CvProjectPoints,"
                                   "BM_D3pProjectWithJacobians:BM_CvProjectPointsWithJacobians");
}
