// The 44 tape measurements of one rest-pose shape (BodyMeasurer::Measure,
// from posed vertices), beside the proportioning measurements of issue 3
// (8 measurements, sections over every triangle of the mesh) in the same run.

#include <benchmark/benchmark.h>

#include "bench/bench_main.h"
#include "body/anthropometry.h"
#include "body/default_model.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_function.h"

namespace {

constexpr unsigned kSeed = 0;  // nothing random

struct Scene {
  d3p::BodyModel model;
  std::unique_ptr<d3p::BodyMeasurer> measurer;
  std::vector<Eigen::Vector3d> vertices, joints;
};

Scene& GetScene() {
  static Scene s = [] {
    Scene scene;
    d3p::DefaultModelOptions options;
    options.data_dir = d3p::ConfiguredDataDir();
    scene.model = d3p::BuildDefaultBodyModel(options);
    scene.measurer = std::make_unique<d3p::BodyMeasurer>(scene.model);
    d3p::BodyEvaluator e(scene.model);
    d3p::BodyParameters p;
    p.alpha[0] = 0.5;
    e.Evaluate(p);
    scene.vertices = e.vertices();
    for (int j = 0; j < d3p::Skeleton::Default().num_joints(); ++j) scene.joints.push_back(e.Joint(j));
    return scene;
  }();
  return s;
}

void BM_Measure44(benchmark::State& state) {
  Scene& s = GetScene();
  for (auto _ : state) benchmark::DoNotOptimize(s.measurer->Measure(s.vertices, s.joints));
}

void BM_ProportionMeasurementsBaseline(benchmark::State& state) {
  Scene& s = GetScene();
  for (auto _ : state) benchmark::DoNotOptimize(d3p::ProportionMeasurements(s.model, s.vertices));
}

// The fit's function: skeleton and the measured vertices posed, then measured.
void BM_ShapeFunction(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::ShapeMeasurementFunction f(s.model, *s.measurer);
  d3p::BodyParameters p;
  for (auto _ : state) {
    p.alpha[0] += 1e-6;
    benchmark::DoNotOptimize(f(p));
  }
  state.counters["vertices_read"] = static_cast<double>(s.measurer->required_vertices().size());
}

// Baseline for it: the whole body evaluated, then measured.
void BM_FullEvaluationThenMeasure(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::BodyEvaluator e(s.model);
  d3p::BodyParameters p;
  for (auto _ : state) {
    p.alpha[0] += 1e-6;
    benchmark::DoNotOptimize(d3p::MeasureShape(*s.measurer, &e, p));
  }
}

BENCHMARK(BM_ShapeFunction)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullEvaluationThenMeasure)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Measure44)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProportionMeasurementsBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, "default model, 26,758 vertices", "BM_Measure44:BM_ProportionMeasurementsBaseline,BM_ShapeFunction:BM_FullEvaluationThenMeasure");
}
