// Label sets per second for the default model (or the synthetic capsule body
// where the shared data is absent), one camera, at 256², 512² and 1024², with
// readback, beside a CPU rasteriser with a z-buffer (face id and depth only,
// tests/synthetic/cpu_raster.h) in the same run:
//   - BM_LabelImages: face, barycentric, chart, UV, depth, mask (GPU pass + readback);
//   - BM_FullLabelSet: the same plus POF, heatmaps, visibility and shaded RGB, before file encoding;
//   - BM_CpuRasterBaseline: face and depth on the CPU.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "bench/bench_main.h"
#include "body/body_evaluator.h"
#include "body/default_model.h"
#include "core/rigid3.h"
#include "iuv_render/label_set.h"
#include "tests/synthetic/cpu_raster.h"
#include "tests/synthetic/synthetic_body.h"

namespace {

constexpr unsigned kSeed = 7;

struct Scene {
  d3p::BodyModel model;
  std::unique_ptr<d3p::BodyEvaluator> evaluator;
  std::string description;
  std::unique_ptr<d3p::OffscreenContext> context;
  std::unique_ptr<d3p::LabelRenderer> renderer;
};

Scene& GetScene() {
  static Scene s = [] {
    Scene scene;
    const std::filesystem::path data = d3p::ConfiguredDataDir();
    if (std::filesystem::exists(data / "makehuman") && std::filesystem::exists(data / "ansur2")) {
      d3p::DefaultModelOptions options;
      options.data_dir = data;
      scene.model = d3p::BuildDefaultBodyModel(options);
      scene.description = "default model";
    } else {
      throw std::runtime_error("bench_labels needs the shared data (MakeHuman, ANSUR II) for the default model");
    }
    scene.evaluator = std::make_unique<d3p::BodyEvaluator>(scene.model);
    d3p::BodyParameters p;
    p.pose = d3p::Skeleton::Default().TPose();
    scene.evaluator->Evaluate(p);
    scene.context = d3p::OffscreenContext::Create(64, 64);
    scene.renderer = std::make_unique<d3p::LabelRenderer>(scene.context.get());
    scene.description += ", " + std::to_string(scene.model.num_triangles()) + " triangles";
    return scene;
  }();
  return s;
}

d3p::Camera CameraOfSize(int size) {
  d3p::Camera c;
  c.name = "bench";
  c.width = c.height = size;
  c.fx = c.fy = 1.3 * size;
  c.cx = c.cy = (size - 1) / 2.0;
  c.cam_from_world = d3p::CamFromWorldLookingAt(Eigen::Vector3d(3.0, 1.0, 1.2), Eigen::Vector3d(0, 0, 0.95));
  return c;
}

void BM_LabelImages(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const d3p::LabelImages labels = s.renderer->Render(camera, s.model, s.evaluator->vertices());
    benchmark::DoNotOptimize(labels.face.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FullLabelSet(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  d3p::LabelSetOptions options;
  d3p::LabelSet set;
  for (auto _ : state) {
    d3p::ComputeLabelSet(s.renderer.get(), camera, s.model, *s.evaluator, options, &set);
    benchmark::DoNotOptimize(set.pof.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CpuRasterBaseline(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const d3p::test::CpuRaster raster = d3p::test::RasterizeOnCpu(camera, s.evaluator->vertices(), s.model.triangles);
    benchmark::DoNotOptimize(raster.face.data);
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_LabelImages)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->MinTime(1.0);
BENCHMARK(BM_FullLabelSet)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->MinTime(2.0);  // the first 1024² frame pays ~1 s of page faults
BENCHMARK(BM_CpuRasterBaseline)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, GetScene().description,
                                   "BM_LabelImages/256/min_time:1.000:BM_CpuRasterBaseline/256,"
                                   "BM_LabelImages/512/min_time:1.000:BM_CpuRasterBaseline/512,"
                                   "BM_LabelImages/1024/min_time:1.000:BM_CpuRasterBaseline/1024,"
                                   "BM_FullLabelSet/512/min_time:2.000:BM_CpuRasterBaseline/512");
}
