// The 44 tape measurements of rest-pose shapes (BodyMeasurer::Measure, from
// posed vertices; shapes drawn from the installed learned prior, seeded, a
// new one on every call; after a whole-body evaluation and as the fit's
// function measures), beside the default model's proportioning measurements
// (model_build/proportioning.h: 8 measurements, sections over every triangle
// of the mesh) on the same shapes in the same run;
// the fit's function beside evaluating the whole body; and one shape fit per
// global method (PSO, CRS2, ESCH, ISRES, MLSL) with the residual reached.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "bench/bench_main.h"
#include "body/model_location.h"
#include "core/ansur.h"
#include "model_build/proportioning.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/shape_function.h"
#include "shape_from_measurements/tape_sheet.h"

namespace {

constexpr unsigned kSeed = 0;  // the shapes drawn from the prior

// The learned prior the build installs beside the binaries, as `d3p shape fit` uses it.
const d3p::ShapePrior& Prior() {
  static const d3p::ShapePrior prior = d3p::LoadShapePrior();
  return prior;
}

struct Scene {
  d3p::BodyModel model;
  std::unique_ptr<d3p::BodyMeasurer> measurer;
  std::vector<d3p::BodyParameters> shapes;  // drawn from the prior, clipped to the fit's ±4σ box
};

Scene& GetScene() {
  static Scene s = [] {
    Scene scene;
    scene.model =
        d3p::LoadDefaultBodyModel();  // the installed model (centred on the ANSUR II means)
    scene.measurer = std::make_unique<d3p::BodyMeasurer>(scene.model);
    std::mt19937 rng(kSeed);
    for (int i = 0; i < 256; ++i)
      scene.shapes.push_back(d3p::ShapeFromStandardised(
          scene.model, Prior().Sample(rng).cwiseMax(-4.0).cwiseMin(4.0)));
    return scene;
  }();
  return s;
}

// The next shape posed by `e`, outside the timed part, with its joints.
// A new shape on every call, as in the fit, with its vertices just written
// by the evaluator, so they are in the cache and the branches meet a new
// section each time. (Measuring one shape over and over lets the branch
// predictor learn its sections, and cycling through stored bodies without
// the evaluator measures memory instead; docs/measurements.md has the
// numbers.)
void PoseNextShape(benchmark::State& state, const Scene& s, size_t* next, d3p::BodyEvaluator* e,
                   std::vector<Eigen::Vector3d>* joints) {
  state.PauseTiming();
  e->Evaluate(s.shapes[(*next)++ % s.shapes.size()]);
  joints->resize(d3p::Skeleton::Default().num_joints());
  for (size_t j = 0; j < joints->size(); ++j) (*joints)[j] = e->Joint(static_cast<int>(j));
  state.ResumeTiming();
}

void BM_Measure44(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::BodyEvaluator e(s.model);
  std::vector<Eigen::Vector3d> joints;
  size_t next = 0;
  for (auto _ : state) {
    const d3p::ShapeOffsetVector& beta = s.shapes[next % s.shapes.size()].beta;
    PoseNextShape(state, s, &next, &e, &joints);
    benchmark::DoNotOptimize(s.measurer->Measure(e.vertices(), joints, beta));
  }
}

// The same 44 as the fit's function measures them: only the skeleton and
// the vertices the measurer reads posed for the next shape (outside the
// timed part, ShapeMeasurementFunction::PoseRequired), then measured. The
// whole-body evaluation before BM_Measure44 streams the model's skinning
// data (megabytes) through the cache and evicts the measurer's bands;
// posing the few thousand vertices it reads does not, so this is the cost
// inside a fit.
void BM_Measure44InTheFit(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::ShapeMeasurementFunction f(s.model, *s.measurer);
  d3p::MeasurementVector m;
  size_t next = 0, left = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.PoseRequired(s.shapes[next++ % s.shapes.size()]);
    state.ResumeTiming();
    left += !f.MeasurePosed(&m);  // then the fit measures the whole body
    benchmark::DoNotOptimize(m);
  }
  state.counters["left_band"] = static_cast<double>(left);
}

void BM_ProportionMeasurementsBaseline(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::BodyEvaluator e(s.model);
  std::vector<Eigen::Vector3d> joints;
  size_t next = 0;
  for (auto _ : state) {
    PoseNextShape(state, s, &next, &e, &joints);
    benchmark::DoNotOptimize(d3p::ProportionMeasurements(s.model, e.vertices()));
  }
}

// The fit's function: skeleton and the measured vertices posed, then
// measured; a new shape from the prior on every call, as the swarm and the
// local stages evaluate.
void BM_ShapeFunction(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::ShapeMeasurementFunction f(s.model, *s.measurer);
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f(s.shapes[i++ % s.shapes.size()]));
  state.counters["vertices_read"] = static_cast<double>(s.measurer->required_vertices().size());
}

// Baseline for it: the whole body evaluated, then measured.
void BM_FullEvaluationThenMeasure(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::BodyEvaluator e(s.model);
  size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(d3p::MeasureShape(*s.measurer, &e, s.shapes[i++ % s.shapes.size()]));
}

// One fit of the first male subject of the shared ANSUR II split (all 44
// measurements) by each global method, each followed by LM and BOBYQA, with
// the installed learned prior; the counters give the residual reached and
// the evaluations spent.
void BM_FitShape(benchmark::State& state) {
  Scene& s = GetScene();
  static const auto subjects =
      d3p::ReadAnsurSubjects(d3p::AnsurSharedFiles(d3p::ConfiguredDataDir() / "ansur2")[0]);
  const auto methods = {d3p::ShapeFitMethod::kPso, d3p::ShapeFitMethod::kCrs2,
                        d3p::ShapeFitMethod::kEsch, d3p::ShapeFitMethod::kIsres,
                        d3p::ShapeFitMethod::kMlsl};
  d3p::ShapeFitOptions options;
  options.method = *(methods.begin() + state.range(0));
  options.seed = kSeed + 1;
  const bool learned = std::filesystem::exists(d3p::DefaultShapePriorPath());
  const d3p::ShapePrior& prior = Prior();
  d3p::ShapeFitSummary r;
  for (auto _ : state) r = d3p::FitShape(s.model, *s.measurer, subjects[0].second, prior, options);
  state.SetLabel(std::string(d3p::ShapeFitMethodName(options.method)) +
                 (learned ? ", learned prior" : ", standard normal prior"));
  state.counters["residual_mm"] = r.mean_abs_residual_mm;
  state.counters["global_evals"] = r.global_evaluations;
  state.counters["local_evals"] = r.local_evaluations;
  // The global search alone, for the residual it reaches by itself.
  options.refine = false;
  const d3p::ShapeFitSummary g =
      d3p::FitShape(s.model, *s.measurer, subjects[0].second, prior, options);
  state.counters["global_only_residual_mm"] = g.mean_abs_residual_mm;
}

BENCHMARK(BM_FitShape)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_ShapeFunction)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullEvaluationThenMeasure)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Measure44)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_Measure44InTheFit)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_ProportionMeasurementsBaseline)->Unit(benchmark::kMicrosecond)->MinTime(1.0);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(
      argc, argv, kSeed, "default model, 26,758 vertices",
      "BM_Measure44:BM_ProportionMeasurementsBaseline,BM_Measure44InTheFit:BM_"
      "ProportionMeasurementsBaseline,BM_ShapeFunction:BM_FullEvaluationThenMeasure,BM_FitShape/1/"
      "iterations:1:BM_FitShape/0/iterations:1");
}
