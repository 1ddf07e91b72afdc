// Body evaluation: sparse-weight skinning of a 25,000-vertex synthetic body
// against a straightforward dense-weights loop (every joint for every vertex),
// and analytic joint Jacobians against central finite differences, each pair
// in the same run. The synthetic body stands in until the default model exists.

#include <benchmark/benchmark.h>

#include "bench/bench_main.h"
#include "body/skinning.h"
#include "tests/synthetic/synthetic_body.h"

namespace {

constexpr unsigned kSeed = 7;
constexpr int kPointsPerBone = 1137;  // 22 bones of non-zero length → 25,014 vertices

struct Body {
  const d3p::Skeleton& skeleton = d3p::Skeleton::Default();
  d3p::SkeletonRest rest = d3p::SkeletonRest::Proportional(skeleton);
  d3p::SkinnedMesh mesh = d3p::test::CapsuleBody(skeleton, rest, kPointsPerBone, kSeed);
  d3p::PoseVector pose = skeleton.Clamp(d3p::PoseVector::Constant(0.3));
  d3p::BoneScaleVector alpha = d3p::BoneScaleVector::Constant(0.02);
  d3p::ShapeOffsetVector beta = d3p::ShapeOffsetVector::Constant(0.5);
};

const Body& GetBody() {
  static const Body body;
  return body;
}

void BM_SkinningSparse(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::SkinningEvaluator evaluator(b.skeleton, b.rest, b.mesh);
  for (auto _ : state) {
    evaluator.Evaluate(b.pose, b.alpha, b.beta);
    benchmark::DoNotOptimize(evaluator.vertices().data());
  }
  state.counters["vertices"] = b.mesh.num_vertices();
}

// Baseline: the same LBS with a dense vertices × joints weight matrix.
void BM_SkinningDenseBaseline(benchmark::State& state) {
  const Body& b = GetBody();
  const int n = b.mesh.num_vertices(), joints = b.skeleton.num_joints();
  Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(n, joints);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d3p::kMaxInfluences; ++k) {
      if (b.mesh.influence_joints[i][k] >= 0) weights(i, b.mesh.influence_joints[i][k]) = b.mesh.influence_weights[i][k];
    }
  }
  const Eigen::MatrixXd basis_t = b.mesh.shape_basis.ToDense(n).transpose();  // a dense basis
  d3p::SkeletonKinematics kinematics(b.skeleton, b.rest);
  std::vector<Eigen::Vector3d> out(n);
  for (auto _ : state) {
    kinematics.Evaluate(b.pose, b.alpha);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d shaped = b.mesh.rest_vertices[i] + basis_t.middleCols<3>(3 * i).transpose() * b.beta;
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int j = 0; j < joints; ++j) {
        const double w = weights(i, j);
        if (w == 0) continue;
        const Eigen::Isometry3d& frame = kinematics.world_from_joint(j);
        v += w * (frame.linear() * (kinematics.SegmentScale(j) * (shaped - b.rest.joint_positions[j])) + frame.translation());
      }
      out[i] = v;
    }
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_JointJacobiansAnalytic(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::SkeletonKinematics kinematics(b.skeleton, b.rest);
  Eigen::Matrix<double, 3, d3p::kNumPoseDofs> d_pose;
  Eigen::Matrix<double, 3, d3p::kNumBoneScales> d_alpha;
  for (auto _ : state) {
    kinematics.Evaluate(b.pose, b.alpha);
    for (int j = 0; j < b.skeleton.num_joints(); ++j) {
      kinematics.JointJacobians(j, &d_pose, &d_alpha);
      benchmark::DoNotOptimize(d_pose.data());
      benchmark::DoNotOptimize(d_alpha.data());
    }
  }
}

// Baseline: central differences over the 45 + 8 parameters.
void BM_JointJacobiansFiniteDifferenceBaseline(benchmark::State& state) {
  const Body& b = GetBody();
  d3p::SkeletonKinematics kinematics(b.skeleton, b.rest);
  const int joints = b.skeleton.num_joints();
  Eigen::MatrixXd jacobian(3 * joints, d3p::kNumPoseDofs + d3p::kNumBoneScales);
  std::vector<Eigen::Vector3d> plus(joints);
  const double h = 1e-6;
  for (auto _ : state) {
    for (int k = 0; k < d3p::kNumPoseDofs + d3p::kNumBoneScales; ++k) {
      d3p::PoseVector pose = b.pose;
      d3p::BoneScaleVector alpha = b.alpha;
      double& x = k < d3p::kNumPoseDofs ? pose[k] : alpha[k - d3p::kNumPoseDofs];
      x += h;
      kinematics.Evaluate(pose, alpha);
      for (int j = 0; j < joints; ++j) plus[j] = kinematics.JointPosition(j);
      x -= 2 * h;
      kinematics.Evaluate(pose, alpha);
      for (int j = 0; j < joints; ++j) jacobian.block<3, 1>(3 * j, k) = (plus[j] - kinematics.JointPosition(j)) / (2 * h);
    }
    benchmark::DoNotOptimize(jacobian.data());
  }
}

BENCHMARK(BM_SkinningSparse)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SkinningDenseBaseline)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_JointJacobiansAnalytic)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_JointJacobiansFiniteDifferenceBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, std::to_string(GetBody().mesh.num_vertices()) + " vertices",
                                   "BM_SkinningSparse:BM_SkinningDenseBaseline,"
                                   "BM_JointJacobiansAnalytic:BM_JointJacobiansFiniteDifferenceBaseline");
}
