// Body evaluation on the default model (the built one; the
// synthetic capsule body of the same size stands in where the data is absent):
//   - full evaluation (all vertices, sparse weights, sparse β basis) against a
//     straightforward dense loop (every joint for every vertex, dense β basis);
//   - the 18 keypoints with their θ/α/β Jacobians against the same keypoints
//     from dense full evaluations and central differences;
//   - skeleton joint Jacobians, analytic against central differences.
// Each pair runs in the same process; bench/run reports the ratios.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "bench/bench_main.h"
#include "body/body_evaluator.h"
#include "body/model_location.h"
#include "simulation/synthetic_body.h"

namespace {

constexpr unsigned kSeed = 7;

struct Body {
  d3p::BodyModel model;
  std::string description;
  d3p::BodyParameters parameters;
};

const Body& GetBody() {
  static const Body body = [] {
    Body b;
    const d3p::Skeleton& skeleton = d3p::Skeleton::Default();
    if (std::filesystem::exists(d3p::DefaultBodyModelPath())) {
      b.model = d3p::LoadDefaultBodyModel();  // the installed model (centred on the ANSUR II means)
      b.description = "default model";
    } else {
      // 22 bones of non-zero length × 1216 points ≈ the default model's 26,758 vertices.
      b.model.rest = d3p::SkeletonRest::Proportional(skeleton);
      b.model.mesh = d3p::simulation::CapsuleBody(skeleton, b.model.rest, 1216, kSeed);
      b.description = "synthetic capsule body (no built default model)";
      for (int k = 0; k < d3p::kNumKeypoints; ++k)
        b.model.keypoints[k].joints = {{k % skeleton.num_joints(), 1.0}};
    }
    b.description += ", " + std::to_string(b.model.num_vertices()) + " vertices";
    b.parameters.pose = skeleton.Clamp(d3p::PoseVector::Constant(0.3));
    b.parameters.alpha = d3p::BoneScaleVector::Constant(0.02);
    b.parameters.beta = d3p::ShapeOffsetVector::Constant(0.5);
    return b;
  }();
  return body;
}

// The dense baseline: a vertices × joints weight matrix and a dense 3N × 28 basis.
struct DenseBody {
  Eigen::MatrixXd weights, basis;
  explicit DenseBody(const d3p::BodyModel& m) {
    const int n = m.num_vertices(), joints = d3p::Skeleton::Default().num_joints();
    weights = Eigen::MatrixXd::Zero(n, joints);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < d3p::kMaxInfluences; ++k) {
        if (m.mesh.influence_joints[i][k] >= 0)
          weights(i, m.mesh.influence_joints[i][k]) = m.mesh.influence_weights[i][k];
      }
    }
    basis = m.mesh.shape_basis.ToDense(n);
  }
  // Vertex i posed, every joint visited.
  Eigen::Vector3d Vertex(const d3p::BodyModel& m, const d3p::SkeletonKinematics& k,
                         const d3p::ShapeOffsetVector& beta, int i) const {
    const Eigen::Vector3d shaped = m.mesh.rest_vertices[i] + basis.middleRows<3>(3 * i) * beta;
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int j = 0; j < weights.cols(); ++j) {
      const double w = weights(i, j);
      if (w == 0) continue;
      const Eigen::Isometry3d& frame = k.world_from_joint(j);
      v += w * (frame.linear() * (k.SegmentScale(j) * (shaped - m.rest.joint_positions[j])) +
                frame.translation());
    }
    return v;
  }
};

void BM_FullEvaluation(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::BodyEvaluator evaluator(b.model);
  for (auto _ : state) {
    evaluator.Evaluate(b.parameters);
    benchmark::DoNotOptimize(evaluator.vertices().data());
  }
  state.counters["vertices"] = b.model.num_vertices();
}

void BM_FullEvaluationDenseBaseline(benchmark::State& state) {
  const Body& b = GetBody();
  const DenseBody dense(b.model);
  d3p::SkeletonKinematics kinematics(d3p::Skeleton::Default(), b.model.rest);
  std::vector<Eigen::Vector3d> out(b.model.num_vertices());
  for (auto _ : state) {
    kinematics.Evaluate(b.parameters.pose, b.parameters.alpha);
    for (int i = 0; i < b.model.num_vertices(); ++i)
      out[i] = dense.Vertex(b.model, kinematics, b.parameters.beta, i);
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_KeypointsWithJacobians(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::BodyEvaluator evaluator(b.model);
  d3p::PoseJacobian d_pose;
  d3p::AlphaJacobian d_alpha;
  d3p::BetaJacobian d_beta;
  for (auto _ : state) {
    evaluator.EvaluateKeypoints(b.parameters);
    for (int k = 0; k < d3p::kNumKeypoints; ++k) {
      evaluator.KeypointJacobians(k, &d_pose, &d_alpha, &d_beta);
      benchmark::DoNotOptimize(d_pose.data());
      benchmark::DoNotOptimize(d_beta.data());
    }
  }
}

// Baseline: keypoints from dense evaluation of the joints and keypoint
// vertices, Jacobians by central differences over all 79 parameters.
void BM_KeypointsWithJacobiansDenseBaseline(benchmark::State& state) {
  const Body& b = GetBody();
  const DenseBody dense(b.model);
  d3p::SkeletonKinematics kinematics(d3p::Skeleton::Default(), b.model.rest);
  auto keypoints = [&](const d3p::BodyParameters& p,
                       std::array<Eigen::Vector3d, d3p::kNumKeypoints>* out) {
    kinematics.Evaluate(p.pose, p.alpha);
    for (int k = 0; k < d3p::kNumKeypoints; ++k) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (const auto& [j, w] : b.model.keypoints[k].joints) x += w * kinematics.JointPosition(j);
      for (const auto& [v, w] : b.model.keypoints[k].vertices)
        x += w * dense.Vertex(b.model, kinematics, p.beta, v);
      (*out)[k] = x;
    }
  };
  constexpr int kParams = d3p::kNumPoseDofs + d3p::kNumBoneScales + d3p::kNumShapeOffsets;
  Eigen::Matrix<double, 3 * d3p::kNumKeypoints, kParams> jacobian;
  std::array<Eigen::Vector3d, d3p::kNumKeypoints> plus, minus;
  const double h = 1e-6;
  for (auto _ : state) {
    keypoints(b.parameters, &plus);
    for (int c = 0; c < kParams; ++c) {
      d3p::BodyParameters p = b.parameters, q = b.parameters;
      auto bump = [&](d3p::BodyParameters* x, double d) {
        if (c < d3p::kNumPoseDofs)
          x->pose[c] += d;
        else if (c < d3p::kNumPoseDofs + d3p::kNumBoneScales)
          x->alpha[c - d3p::kNumPoseDofs] += d;
        else
          x->beta[c - d3p::kNumPoseDofs - d3p::kNumBoneScales] += d;
      };
      bump(&p, h);
      bump(&q, -h);
      keypoints(p, &plus);
      keypoints(q, &minus);
      for (int k = 0; k < d3p::kNumKeypoints; ++k)
        jacobian.block<3, 1>(3 * k, c) = (plus[k] - minus[k]) / (2 * h);
    }
    benchmark::DoNotOptimize(jacobian.data());
  }
}

void BM_JointJacobiansAnalytic(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::SkeletonKinematics kinematics(d3p::Skeleton::Default(), b.model.rest);
  Eigen::Matrix<double, 3, d3p::kNumPoseDofs> d_pose;
  Eigen::Matrix<double, 3, d3p::kNumBoneScales> d_alpha;
  for (auto _ : state) {
    kinematics.Evaluate(b.parameters.pose, b.parameters.alpha);
    for (int j = 0; j < d3p::Skeleton::Default().num_joints(); ++j) {
      kinematics.JointJacobians(j, &d_pose, &d_alpha);
      benchmark::DoNotOptimize(d_pose.data());
      benchmark::DoNotOptimize(d_alpha.data());
    }
  }
}

// Baseline: central differences over the 45 + 8 parameters.
void BM_JointJacobiansFiniteDifferenceBaseline(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::SkeletonKinematics kinematics(d3p::Skeleton::Default(), b.model.rest);
  const int joints = d3p::Skeleton::Default().num_joints();
  Eigen::MatrixXd jacobian(3 * joints, d3p::kNumPoseDofs + d3p::kNumBoneScales);
  std::vector<Eigen::Vector3d> plus(joints);
  const double h = 1e-6;
  for (auto _ : state) {
    for (int k = 0; k < d3p::kNumPoseDofs + d3p::kNumBoneScales; ++k) {
      d3p::PoseVector pose = b.parameters.pose;
      d3p::BoneScaleVector alpha = b.parameters.alpha;
      double& x = k < d3p::kNumPoseDofs ? pose[k] : alpha[k - d3p::kNumPoseDofs];
      x += h;
      kinematics.Evaluate(pose, alpha);
      for (int j = 0; j < joints; ++j) plus[j] = kinematics.JointPosition(j);
      x -= 2 * h;
      kinematics.Evaluate(pose, alpha);
      for (int j = 0; j < joints; ++j)
        jacobian.block<3, 1>(3 * j, k) = (plus[j] - kinematics.JointPosition(j)) / (2 * h);
    }
    benchmark::DoNotOptimize(jacobian.data());
  }
}

BENCHMARK(BM_FullEvaluation)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullEvaluationDenseBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KeypointsWithJacobians)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KeypointsWithJacobiansDenseBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_JointJacobiansAnalytic)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_JointJacobiansFiniteDifferenceBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(
      argc, argv, kSeed, GetBody().description,
      "BM_FullEvaluation:BM_FullEvaluationDenseBaseline,"
      "BM_KeypointsWithJacobians:BM_KeypointsWithJacobiansDenseBaseline,"
      "BM_JointJacobiansAnalytic:BM_JointJacobiansFiniteDifferenceBaseline");
}
