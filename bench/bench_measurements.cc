// The 44 tape measurements of one rest-pose shape (BodyMeasurer::Measure,
// from posed vertices), beside the proportioning measurements of issue 3
// (8 measurements, sections over every triangle of the mesh) in the same run;
// the fit's function beside evaluating the whole body; and one shape fit per
// global method (PSO, CRS2, ESCH, ISRES, MLSL) with the residual reached.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "bench/bench_main.h"
#include "body/anthropometry.h"
#include "body/default_model.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/shape_function.h"
#include "shape_from_measurements/tape_sheet.h"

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
    scene.model = d3p::LoadDefaultBodyModel();  // the installed model (centred on the ANSUR II means)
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

// One fit of the first male subject of the shared ANSUR II split (all 44
// measurements) by each global method, each followed by LM and BOBYQA, with
// the installed learned prior; the counters give the residual reached and
// the evaluations spent.
void BM_FitShape(benchmark::State& state) {
  Scene& s = GetScene();
  static const auto subjects = d3p::ReadAnsurSubjects(d3p::AnsurSharedFiles(d3p::ConfiguredDataDir() / "ansur2")[0]);
  const auto methods = {d3p::ShapeFitMethod::kPso, d3p::ShapeFitMethod::kCrs2, d3p::ShapeFitMethod::kEsch, d3p::ShapeFitMethod::kIsres,
                        d3p::ShapeFitMethod::kMlsl};
  d3p::ShapeFitOptions options;
  options.method = *(methods.begin() + state.range(0));
  options.seed = kSeed + 1;
  // The learned prior the build installs beside the binaries, as `d3p shape fit` uses it.
  static const std::filesystem::path prior_path = d3p::InstalledSharePath("shape_prior.json");
  static const bool learned = std::filesystem::exists(prior_path);
  static const d3p::ShapePrior prior =
      learned ? d3p::ShapePrior::Read(prior_path) : d3p::ShapePrior::StandardNormal(d3p::kNumBoneScales + d3p::kNumShapeOffsets);
  d3p::ShapeFitReport r;
  for (auto _ : state) r = d3p::FitShape(s.model, *s.measurer, subjects[0].second, prior, options);
  state.SetLabel(std::string(d3p::ShapeFitMethodName(options.method)) + (learned ? ", learned prior" : ", standard normal prior"));
  state.counters["residual_mm"] = r.mean_abs_residual_mm;
  state.counters["global_evals"] = r.global_evaluations;
  state.counters["local_evals"] = r.local_evaluations;
  // The global search alone, for the residual it reaches by itself.
  options.refine = false;
  const d3p::ShapeFitReport g = d3p::FitShape(s.model, *s.measurer, subjects[0].second, prior, options);
  state.counters["global_only_residual_mm"] = g.mean_abs_residual_mm;
}

BENCHMARK(BM_FitShape)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_ShapeFunction)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullEvaluationThenMeasure)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Measure44)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ProportionMeasurementsBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, "default model, 26,758 vertices", "BM_Measure44:BM_ProportionMeasurementsBaseline,BM_ShapeFunction:BM_FullEvaluationThenMeasure,BM_FitShape/1/iterations:1:BM_FitShape/0/iterations:1");
}
