// Cross-validation and triangulation of one frame (18 joints × 4 views of the
// synthetic studio, σ 2 px, 10% outliers, 5% missed, swaps in one view): the
// 18 px rule with refinement and covariance, beside plain all-views DLT on
// the same detections in the same run (both undistort every detection). And
// the whole sequence pipeline (association, swap repair, gap filling) per frame.
// items/s = frames per second, on one core.

#include <benchmark/benchmark.h>

#include "bench/bench_main.h"
#include "groundtruth/cross_validation.h"
#include "groundtruth/joints3d.h"
#include "simulation/studio.h"

namespace {

constexpr unsigned kSeed = 7;  // the detection noise

struct Scene {
  std::vector<d3p::Camera> cameras = d3p::simulation::StudioCameras();
  std::vector<d3p::FrameDetections> frames;
  Scene() {
    d3p::simulation::DetectionNoiseOptions noise;
    noise.seed = kSeed;
    noise.swap_view = 2;
    frames = d3p::simulation::SimulateDetections(cameras, {d3p::simulation::WalkingFigure(500, 50)},
                                                 noise);
  }
};
const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

// The rays of frame f's subject detections for joint k, as TriangulateSequence makes them with its
// default options.
void Rays(const d3p::Triangulator& t, const d3p::FrameDetections& f, int k,
          std::vector<d3p::ViewRay>* rays) {
  static const d3p::Joints3dOptions options;
  rays->clear();
  for (int v = 0; v < t.num_views(); ++v) {
    if (f.views[v].empty()) continue;
    const d3p::Keypoint2D& d = f.views[v][0][k];
    if (options.Uses(d))
      rays->push_back(t.Ray(v, {d.x, d.y}, options.detection_sigma_px / std::sqrt(d.confidence)));
  }
}

void BM_CrossValidateFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  const d3p::Triangulator t(s.cameras);
  const d3p::CrossValidator validator(t);
  std::vector<d3p::ViewRay> rays;
  std::array<d3p::JointEstimate, d3p::kNumKeypoints> joints;
  size_t i = 0;
  for (auto _ : state) {
    const d3p::FrameDetections& f = s.frames[i++ % s.frames.size()];
    for (int k = 0; k < d3p::kNumKeypoints; ++k) {
      Rays(t, f, k, &rays);
      const std::optional<Eigen::Vector3d> previous =
          joints[k].valid() ? std::optional(joints[k].point) : std::nullopt;
      validator.Estimate(rays, previous, &joints[k]);
    }
    benchmark::DoNotOptimize(joints);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_AllViewsDltFrameBaseline(benchmark::State& state) {
  const Scene& s = GetScene();
  const d3p::Triangulator t(s.cameras);
  std::vector<d3p::ViewRay> rays;
  size_t i = 0;
  for (auto _ : state) {
    const d3p::FrameDetections& f = s.frames[i++ % s.frames.size()];
    for (int k = 0; k < d3p::kNumKeypoints; ++k) {
      Rays(t, f, k, &rays);
      benchmark::DoNotOptimize(t.Linear(rays));
    }
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TriangulateSequence(benchmark::State& state) {
  const Scene& s = GetScene();
  for (auto _ : state) benchmark::DoNotOptimize(d3p::TriangulateSequence(s.cameras, s.frames, {}));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(s.frames.size()));
}

BENCHMARK(BM_CrossValidateFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AllViewsDltFrameBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TriangulateSequence)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, "18 joints x 4 views, 500 frames",
                                   "BM_CrossValidateFrame:BM_AllViewsDltFrameBaseline");
}
