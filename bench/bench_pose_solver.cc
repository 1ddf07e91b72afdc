// The pose solver per frame, on one core, on the synthetic studio: the
// default body walking CMU 02_01 (every 2nd frame: 60 fps) with an ANSUR-like
// shape (a seeded draw of the learned shape prior), the studio's four
// 1600×1200 cameras, silhouettes rendered by the label renderer, 2D joints
// with σ 2 px noise. Each solve starts from the previous frame's true pose.
//
// - MultiView: 4 views, 2D joints + masks (the studio's ground truth).
// - Monocular: one view with all the runtime's cues: 2D, mask, part
//   orientations, 300 IUV pixels, temporal.
// - FirstFrameShape: the same view's cues with α and β free (from the mean shape).
// - CeresMultiView: the MultiView problem in Ceres (numeric derivatives,
//   joint limits as bounds), the baseline; its final energy is reported
//   beside d3p's (counters final_cost) to show equal minima.
// items/s = frames per second.

#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include <filesystem>
#include <random>

#include "bench/bench_main.h"
#include "body/bvh.h"
#include "body/bvh_retarget.h"
#include "body/model_location.h"
#include "iuv_render/label_renderer.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/shape_prior.h"
#include "simulation/studio.h"
#include "solver/pose_solver.h"

namespace {

constexpr unsigned kSeed = 5;  // the shape draw and the keypoint noise
constexpr int kFrames = 12;

struct Frame {
  d3p::BodyParameters truth;
  std::vector<cv::Mat> masks;
  std::vector<d3p::MaskField> fields;
  d3p::FrameObservation multi_view, monocular;
};

struct Scene {
  d3p::BodyModel model;
  d3p::PosePrior prior;
  std::vector<d3p::Camera> cameras = d3p::simulation::StudioCameras();
  std::vector<Frame> frames;

  Scene() {
    if (!std::filesystem::exists(d3p::DefaultBodyModelPath()))
      throw std::runtime_error("bench_pose_solver needs the built default model");
    model = d3p::LoadDefaultBodyModel();
    prior = d3p::ReadPosePrior(d3p::DefaultPosePriorPath(), d3p::Skeleton::Default());
    const std::filesystem::path bvh =
        d3p::ConfiguredDataDir() / "cmu_mocap/cmu_mb_skeleton/02_01.bvh";
    const d3p::BvhMotion motion = d3p::ReadBvh(bvh);
    d3p::BvhRetargetOptions retarget;
    retarget.first_frame = 100;
    retarget.frame_step = 2;
    retarget.max_frames = kFrames;
    const d3p::RetargetedMotion m = d3p::RetargetBvh(
        motion, *d3p::JointMapForSkeleton(motion), d3p::Skeleton::Default(), model.rest, retarget);
    std::mt19937 rng(kSeed);
    const d3p::BodyParameters shape =
        d3p::ShapeFromStandardised(model, d3p::LoadShapePrior().Sample(rng));
    std::normal_distribution<double> noise(0, 2.0);
    d3p::BodyEvaluator evaluator(model);
    d3p::LabelRenderer renderer(nullptr);
    const Eigen::Vector2d centre =
        m.poses[size_t(kFrames / 2)].head<2>() + model.rest.joint_positions[0].head<2>();
    frames.resize(m.poses.size());
    for (size_t f = 0; f < m.poses.size(); ++f) {
      Frame& frame = frames[f];
      frame.truth = shape;
      frame.truth.pose = d3p::Skeleton::Default().Clamp(m.poses[f]);
      frame.truth.pose.head<2>() -= centre;
      evaluator.Evaluate(frame.truth);
      frame.masks.resize(cameras.size());
      frame.fields.resize(cameras.size());
      for (size_t v = 0; v < cameras.size(); ++v) {
        const d3p::LabelImages labels = renderer.Render(cameras[v], model, evaluator.vertices());
        frame.masks[v] = labels.mask.clone();
        frame.fields[v] = d3p::MaskField(frame.masks[v]);
        d3p::ViewObservation view;
        view.camera = cameras[v];
        view.mask = &frame.fields[v];
        for (int k = 0; k < d3p::kNumKeypoints; ++k) {
          const Eigen::Vector2d p =
              d3p::ProjectWorldPoint(cameras[v], evaluator.keypoints()[size_t(k)]) +
              Eigen::Vector2d(noise(rng), noise(rng));
          view.keypoints[size_t(k)] = {p.x(), p.y(), 1.0};
        }
        if (v == 0) {
          d3p::ViewObservation mono = view;
          const Eigen::Matrix3d r = cameras[v].cam_from_world.RotationMatrix();
          for (int l = 0; l < d3p::kNumLimbs; ++l) {
            mono.limb_directions[size_t(l)] = r * evaluator.limb_directions()[size_t(l)];
            mono.limb_confidence[size_t(l)] = 1;
          }
          std::vector<cv::Point> on;
          cv::findNonZero(labels.mask, on);
          const size_t step = std::max<size_t>(1, on.size() / 300);
          for (size_t i = step / 2; i < on.size(); i += step) {
            const cv::Vec2f uv = labels.uv.at<cv::Vec2f>(on[i]);
            mono.iuv.push_back({Eigen::Vector2d(on[i].x, on[i].y),
                                labels.chart.at<unsigned char>(on[i]),
                                Eigen::Vector2d(uv[0], uv[1])});
          }
          frame.monocular.views.push_back(mono);
        }
        frame.multi_view.views.push_back(view);
      }
      if (f > 0) {
        frame.multi_view.previous_pose = frames[f - 1].truth.pose;
        frame.monocular.previous_pose = frames[f - 1].truth.pose;
      }
    }
  }
};
Scene& GetScene() {
  static Scene scene;
  return scene;
}

template <bool kMonocular>
void SolveFrames(benchmark::State& state, const d3p::PoseSolverOptions& options) {
  Scene& s = GetScene();
  d3p::PoseSolver solver(s.model, &s.prior, options);
  double cost = 0, iterations = 0, first = 0;
  int64_t frames = 0;
  for (auto _ : state) {
    for (size_t f = 1; f < s.frames.size(); ++f) {
      d3p::BodyParameters p = s.frames[f].truth;
      p.pose = s.frames[f - 1].truth.pose;
      if (options.energy.shape == d3p::ShapeUnknowns::kFree) p.alpha.setZero(), p.beta.setZero();
      const d3p::PoseSolverSummary summary =
          solver.Solve(kMonocular ? s.frames[f].monocular : s.frames[f].multi_view, &p);
      cost += summary.final_cost;
      iterations += summary.iterations;
      first += summary.first_stage_iterations;
      ++frames;
    }
  }
  state.SetItemsProcessed(frames);
  state.counters["final_cost"] = cost / double(frames);
  state.counters["iterations"] = iterations / double(frames);
  state.counters["first_stage"] = first / double(frames);
}

void BM_MultiView(benchmark::State& state) { SolveFrames<false>(state, {}); }

void BM_Monocular(benchmark::State& state) { SolveFrames<true>(state, {}); }

void BM_FirstFrameShape(benchmark::State& state) {
  d3p::PoseSolverOptions options;
  options.energy.shape = d3p::ShapeUnknowns::kFree;
  options.energy.mask.reverse = true;
  SolveFrames<true>(state, options);
}

// The multi-view energy (2D with the Cauchy loss, mask, pose prior, temporal)
// as one Ceres residual block over θ; every residual from PoseEnergy in a
// fixed layout (inactive blocks read 0), differentiated numerically.
class EnergyResiduals final : public d3p::ResidualSink {
 public:
  void Add(d3p::EnergyTerm, double, const Residual& r, const Rows&) override {
    for (Eigen::Index i = 0; i < r.size(); ++i) values.push_back(r[i]);
  }
  std::vector<double> values;
};

struct CeresCost {
  d3p::PoseEnergy* energy;
  int residuals;
  bool operator()(double const* const* x, double* r) const {
    d3p::BodyParameters p;
    p.alpha = alpha;
    p.beta = beta;
    p.pose = Eigen::Map<const d3p::PoseVector>(x[0]);
    EnergyResiduals sink;
    // The sink gets Jacobian rows too; only the residuals are kept.
    energy->Evaluate(p, &sink, nullptr);
    std::fill(r, r + residuals, 0.0);
    std::copy_n(sink.values.begin(), std::min<size_t>(sink.values.size(), size_t(residuals)), r);
    return true;
  }
  d3p::BoneScaleVector alpha;
  d3p::ShapeOffsetVector beta;
};

void BM_CeresMultiView(benchmark::State& state) {
  Scene& s = GetScene();
  d3p::PoseEnergyOptions options;
  d3p::PoseEnergy energy(s.model, &s.prior, options);
  double cost = 0;
  int64_t frames = 0;
  for (auto _ : state) {
    for (size_t f = 1; f < s.frames.size(); ++f) {
      energy.SetFrame(s.frames[f].multi_view);
      d3p::PoseVector pose = s.frames[f - 1].truth.pose;
      // Room for every block: 2D, each mask vertex in each view, prior, temporal.
      const int residuals = int(2 * d3p::kNumKeypoints * s.cameras.size() +
                                energy.mask_vertices().size() * s.cameras.size() + 64 + 45);
      auto* functor =
          new CeresCost{&energy, residuals, s.frames[f].truth.alpha, s.frames[f].truth.beta};
      auto* cost_function =
          new ceres::DynamicNumericDiffCostFunction<CeresCost, ceres::CENTRAL>(functor);
      cost_function->AddParameterBlock(d3p::kNumPoseDofs);
      cost_function->SetNumResiduals(residuals);
      ceres::Problem problem;
      problem.AddResidualBlock(cost_function, nullptr, pose.data());
      const d3p::Skeleton& skeleton = d3p::Skeleton::Default();
      for (int d = d3p::kNumRootDofs; d < d3p::kNumPoseDofs; ++d) {
        problem.SetParameterLowerBound(pose.data(), d, skeleton.lower()[d]);
        problem.SetParameterUpperBound(pose.data(), d, skeleton.upper()[d]);
      }
      ceres::Solver::Options o;
      o.max_num_iterations = 30;
      o.function_tolerance = 1e-6;
      o.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(o, &problem, &summary);
      d3p::BodyParameters p = s.frames[f].truth;
      p.pose = pose;
      cost += energy.Evaluate(p, nullptr, nullptr);
      ++frames;
    }
  }
  state.SetItemsProcessed(frames);
  state.counters["final_cost"] = cost / double(frames);
}

BENCHMARK(BM_MultiView)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Monocular)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FirstFrameShape)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_CeresMultiView)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, "default body, 4 views 1600x1200, 11 frames",
                                   "BM_MultiView/min_time:2.000:BM_CeresMultiView/iterations:1");
}
