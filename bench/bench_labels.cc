// Label sets per second for the default model, one camera, at 256², 512² and
// 1024², for each backend (second argument: 0 = CPU raster, 1 = OSMesa with
// readback), beside the simple reference CPU rasteriser (face id and depth
// only, simulation/cpu_raster.h) in the same run:
//   - BM_LabelImages: face, barycentric, chart, UV, depth, mask;
//   - BM_FullLabelSet: the same plus POF limb map, keypoints with visibility and
//     shaded RGB, before file encoding;
//   - BM_EncodeLabelSet: the writer's work for one full set (IUV/mask/RGB PNG,
//     POF and heatmaps expanded to float16 .npy, depth, face ids, labels.json)
//     into a temporary folder;
//   - BM_CpuRasterBaseline: face and depth on the CPU, per-pixel tests.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "bench/bench_main.h"
#include "body/body_evaluator.h"
#include "body/model_location.h"
#include "core/rigid3.h"
#include "iuv_render/label_set.h"
#include "simulation/cpu_raster.h"
#include "simulation/synthetic_body.h"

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
    if (std::filesystem::exists(d3p::DefaultBodyModelPath())) {
      scene.model =
          d3p::LoadDefaultBodyModel();  // the installed model (centred on the ANSUR II means)
      scene.description = "default model";
    } else {
      throw std::runtime_error("bench_labels needs the built default model (" +
                               d3p::DefaultBodyModelPath().string() + ")");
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

d3p::LabelBackend BackendOf(const benchmark::State& state) {
  return state.range(1) == 0 ? d3p::LabelBackend::kCpu : d3p::LabelBackend::kOsMesa;
}

d3p::Camera CameraOfSize(int size) {
  d3p::Camera c;
  c.name = "bench";
  c.width = c.height = size;
  c.fx = c.fy = 1.3 * size;
  c.cx = c.cy = (size - 1) / 2.0;
  c.cam_from_world =
      d3p::CamFromWorldLookingAt(Eigen::Vector3d(3.0, 1.0, 1.2), Eigen::Vector3d(0, 0, 0.95));
  return c;
}

void BM_LabelImages(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  d3p::LabelRenderOptions options;
  options.backend = BackendOf(state);
  for (auto _ : state) {
    const d3p::LabelImages labels =
        s.renderer->Render(camera, s.model, s.evaluator->vertices(), options);
    benchmark::DoNotOptimize(labels.face.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FullLabelSet(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  d3p::LabelSetOptions options;
  options.render.backend = BackendOf(state);
  d3p::LabelSet set;
  for (auto _ : state) {
    d3p::ComputeLabelSet(s.renderer.get(), camera, s.model, *s.evaluator, options, &set);
    benchmark::DoNotOptimize(set.pof_limb.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_EncodeLabelSet(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  d3p::LabelSetOptions options;
  d3p::LabelSet set;
  d3p::ComputeLabelSet(s.renderer.get(), camera, s.model, *s.evaluator, options, &set);
  // Second argument: one label kind's bit (0 iuv … 7 poflimbs), or 8 for all of them.
  if (state.range(1) < 8) options.kinds = 1u << state.range(1);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("d3p_bench_labels_" + std::to_string(::getpid()));
  d3p::BodyParameters parameters;
  for (auto _ : state) {
    d3p::WriteLabelSet(dir, "frame", set, camera, parameters, "0", options);
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations());
}

void BM_CpuRasterBaseline(benchmark::State& state) {
  Scene& s = GetScene();
  const d3p::Camera camera = CameraOfSize(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const d3p::simulation::CpuRaster raster =
        d3p::simulation::RasterizeOnCpu(camera, s.evaluator->vertices(), s.model.triangles);
    benchmark::DoNotOptimize(raster.face.data);
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_LabelImages)
    ->ArgsProduct({{256, 512, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK(BM_FullLabelSet)
    ->ArgsProduct({{256, 512, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);
BENCHMARK(BM_EncodeLabelSet)
    ->ArgsProduct({{256, 512}, {8}})
    ->ArgsProduct({{512}, {0, 1, 2, 3, 4, 5, 6, 7}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CpuRasterBaseline)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(
      argc, argv, kSeed, GetScene().description,
      "BM_LabelImages/256/0/min_time:1.000:BM_CpuRasterBaseline/256,"
      "BM_LabelImages/512/0/min_time:1.000:BM_CpuRasterBaseline/512,"
      "BM_LabelImages/1024/0/min_time:1.000:BM_CpuRasterBaseline/1024,"
      "BM_LabelImages/512/0/min_time:1.000:BM_LabelImages/512/1/min_time:1.000,"
      "BM_FullLabelSet/512/0/min_time:1.000:BM_CpuRasterBaseline/512,"
      "BM_FullLabelSet/512/0/min_time:1.000:BM_FullLabelSet/512/1/min_time:1.000");
}
