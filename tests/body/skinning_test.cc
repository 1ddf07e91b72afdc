#include "body/skinning.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <numbers>
#include <random>

#include "body/body_evaluator.h"
#include "core/error.h"
#include "simulation/synthetic_body.h"

// Counts heap allocations so the tests can check that evaluation allocates nothing.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // malloc/free pairs are deliberate here
#endif
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace d3p {
namespace {

class SkinningTest : public ::testing::Test {
 protected:
  const Skeleton& skeleton = Skeleton::Default();
  SkeletonRest rest = SkeletonRest::Proportional(skeleton);
  SkinnedMesh mesh = simulation::CapsuleBody(skeleton, rest, 40, 3);
  SkinningEvaluator evaluator{skeleton, rest, mesh};

  // Every DOF uniform in ±scale (seeded), clamped to the limits.
  PoseVector RandomPose(unsigned seed, double scale) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-scale, scale);
    PoseVector pose;
    for (int k = 0; k < kNumPoseDofs; ++k) pose[k] = u(rng);
    return skeleton.Clamp(pose);
  }
};

TEST_F(SkinningTest, RestPoseReproducesTheRestMesh) {
  evaluator.Evaluate(PoseVector::Zero(), BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    ASSERT_LT((evaluator.vertices()[i] - mesh.rest_vertices[i]).norm(), 1e-12) << i;
  }
}

TEST_F(SkinningTest, RigidlyBoundVerticesFollowTheirJoint) {
  evaluator.Evaluate(RandomPose(4, 0.5), BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
  int checked = 0;
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    if (mesh.influence_weights[i][0] != 1.0) continue;
    const int j = mesh.influence_joints[i][0];
    const Eigen::Isometry3d& frame = evaluator.kinematics().world_from_joint(j);
    EXPECT_LT((frame.inverse() * evaluator.vertices()[i] -
               (mesh.rest_vertices[i] - rest.joint_positions[j]))
                  .norm(),
              1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST_F(SkinningTest, JacobiansMatchFiniteDifferences) {
  const PoseVector pose = RandomPose(8, 0.5);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  BoneScaleVector alpha;
  for (int k = 0; k < kNumBoneScales; ++k) alpha[k] = 0.1 * u(rng);
  ShapeOffsetVector beta;
  for (int k = 0; k < kNumShapeOffsets; ++k) beta[k] = u(rng);
  evaluator.Evaluate(pose, alpha, beta);
  std::vector<int> probe;
  for (int i = 0; i < mesh.num_vertices(); i += 37) probe.push_back(i);
  std::vector<Eigen::Matrix<double, 3, kNumPoseDofs>> jp(probe.size());
  std::vector<Eigen::Matrix<double, 3, kNumBoneScales>> ja(probe.size());
  std::vector<Eigen::Matrix<double, 3, kNumShapeOffsets>> jb(probe.size());
  for (size_t p = 0; p < probe.size(); ++p)
    evaluator.VertexJacobians(probe[p], &jp[p], &ja[p], &jb[p]);
  const double h = 1e-6;
  auto check = [&](auto perturb, auto column, const std::string& what, int count) {
    for (int k = 0; k < count; ++k) {
      perturb(k, h);
      std::vector<Eigen::Vector3d> plus;
      for (int i : probe) plus.push_back(evaluator.vertices()[i]);
      perturb(k, -h);
      for (size_t p = 0; p < probe.size(); ++p) {
        const Eigen::Vector3d numeric = (plus[p] - evaluator.vertices()[probe[p]]) / (2 * h);
        ASSERT_LT((column(p, k) - numeric).norm(), 1e-7)
            << what << " " << k << " vertex " << probe[p];
      }
    }
  };
  check(
      [&](int k, double d) {
        PoseVector q = pose;
        q[k] += d;
        evaluator.Evaluate(q, alpha, beta);
      },
      [&](size_t p, int k) { return Eigen::Vector3d(jp[p].col(k)); }, "theta", kNumPoseDofs);
  check(
      [&](int k, double d) {
        BoneScaleVector a = alpha;
        a[k] += d;
        evaluator.Evaluate(pose, a, beta);
      },
      [&](size_t p, int k) { return Eigen::Vector3d(ja[p].col(k)); }, "alpha", kNumBoneScales);
  check(
      [&](int k, double d) {
        ShapeOffsetVector b = beta;
        b[k] += d;
        evaluator.Evaluate(pose, alpha, b);
      },
      [&](size_t p, int k) { return Eigen::Vector3d(jb[p].col(k)); }, "beta", kNumShapeOffsets);
}

TEST_F(SkinningTest, BlendedPointIsTheBlendOfItsCornersWithTheirJacobians) {
  const PoseVector pose = RandomPose(12, 0.5);
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(-1, 1);
  ShapeOffsetVector beta;
  for (int k = 0; k < kNumShapeOffsets; ++k) beta[k] = u(rng);
  evaluator.Evaluate(pose, BoneScaleVector::Constant(0.05), beta);
  // Corners anywhere on the body (one chain or several, blended influences
  // or rigid ones), weights from a random barycentric draw.
  std::uniform_int_distribution<int> vertex(0, mesh.num_vertices() - 1);
  int multi_chain = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int count = 1 + trial % 4;
    std::array<int, 4> corners{};
    std::array<double, 4> weights{};
    double total = 0;
    for (int c = 0; c < count; ++c) {
      corners[size_t(c)] = vertex(rng);
      weights[size_t(c)] = 0.1 + std::abs(u(rng));
      total += weights[size_t(c)];
    }
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 3, kNumPoseDofs> expected_jacobian =
        Eigen::Matrix<double, 3, kNumPoseDofs>::Zero();
    for (int c = 0; c < count; ++c) {
      weights[size_t(c)] /= total;
      Eigen::Matrix<double, 3, kNumPoseDofs> j;
      evaluator.VertexJacobians(corners[size_t(c)], &j, nullptr, nullptr);
      expected += weights[size_t(c)] * evaluator.vertices()[size_t(corners[size_t(c)])];
      expected_jacobian += weights[size_t(c)] * j;
    }
    Eigen::Matrix<double, 3, kNumPoseDofs> jacobian;
    const Eigen::Vector3d point =
        evaluator.BlendedPoint(corners.data(), weights.data(), count, &jacobian);
    ASSERT_LT((point - expected).norm(), 1e-12) << "trial " << trial;
    ASSERT_LT((jacobian - expected_jacobian).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_EQ(
        (evaluator.BlendedPoint(corners.data(), weights.data(), count, nullptr) - point).norm(),
        0.0);
    if (count > 1 && mesh.influence_joints[size_t(corners[0])][0] !=
                         mesh.influence_joints[size_t(corners[1])][0])
      ++multi_chain;
  }
  EXPECT_GT(multi_chain, 50);
}

TEST_F(SkinningTest, BlendedPointJacobianMatchesFiniteDifferences) {
  const PoseVector pose = RandomPose(13, 0.5);
  evaluator.EvaluateSkeleton(pose, BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
  // A hand, a foot and the head blended: three chains that share only the root and spine.
  const std::array<int, 3> corners{mesh.num_vertices() / 7, mesh.num_vertices() / 2,
                                   mesh.num_vertices() - 5};
  const std::array<double, 3> weights{0.5, 0.3, 0.2};
  Eigen::Matrix<double, 3, kNumPoseDofs> jacobian;
  evaluator.BlendedPoint(corners.data(), weights.data(), 3, &jacobian);
  const double h = 1e-6;
  for (int k = 0; k < kNumPoseDofs; ++k) {
    PoseVector q = pose;
    q[k] += h;
    evaluator.EvaluateSkeleton(q, BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
    const Eigen::Vector3d plus = evaluator.BlendedPoint(corners.data(), weights.data(), 3, nullptr);
    q[k] -= 2 * h;
    evaluator.EvaluateSkeleton(q, BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
    const Eigen::Vector3d minus =
        evaluator.BlendedPoint(corners.data(), weights.data(), 3, nullptr);
    ASSERT_LT((jacobian.col(k) - (plus - minus) / (2 * h)).norm(), 1e-7) << skeleton.DofName(k);
  }
}

TEST_F(SkinningTest, EvaluationAllocatesNothing) {
  PoseVector pose = skeleton.TPose();
  Eigen::Matrix<double, 3, kNumPoseDofs> jp;
  Eigen::Matrix<double, 3, kNumBoneScales> ja;
  Eigen::Matrix<double, 3, kNumShapeOffsets> jb;
  const long before = g_allocations.load();
  for (int r = 0; r < 3; ++r) {
    evaluator.Evaluate(pose, BoneScaleVector::Constant(0.01), ShapeOffsetVector::Constant(0.5));
    for (int i = 0; i < mesh.num_vertices(); i += 101) evaluator.VertexJacobians(i, &jp, &ja, &jb);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter does see allocations.
  std::vector<double> scratch(100);
  EXPECT_GT(g_allocations.load() - before, 0);
}

TEST_F(SkinningTest, BodyEvaluatorAllocatesNothing) {
  // Keypoints on joints and on vertices, limbs and every Jacobian.
  BodyModel model;
  model.rest = rest;
  model.mesh = mesh;
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (k % 3 == 0)
      model.keypoints[k].vertices = {{(37 * k) % mesh.num_vertices(), 0.5},
                                     {(91 * k + 5) % mesh.num_vertices(), 0.5}};
    else
      model.keypoints[k].joints = {{k % skeleton.num_joints(), 1.0}};
  }
  BodyEvaluator body(model);
  BodyParameters p;
  p.pose = skeleton.TPose();
  p.alpha.setConstant(0.01);
  p.beta.setConstant(0.5);
  PoseJacobian jp;
  AlphaJacobian ja;
  BetaJacobian jb;
  const long before = g_allocations.load();
  for (int r = 0; r < 3; ++r) {
    body.Evaluate(p);
    body.EvaluateKeypoints(p);
    for (int k = 0; k < kNumKeypoints; ++k) body.KeypointJacobians(k, &jp, &ja, &jb);
    for (int l = 0; l < kNumLimbs; ++l) body.LimbJacobians(l, &jp, &ja, &jb);
    for (int j = 0; j < skeleton.num_joints(); ++j) body.JointJacobians(j, &jp, &ja);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

TEST_F(SkinningTest, CheckRejectsBadWeights) {
  SkinnedMesh bad = mesh;
  bad.influence_weights[5][0] += 0.5;
  std::string why;
  EXPECT_FALSE(bad.Check(skeleton.num_joints(), &why));
  EXPECT_NE(why.find("sum to"), std::string::npos) << why;
  EXPECT_THROW(SkinningEvaluator(skeleton, rest, bad), Error);
  bad = mesh;
  bad.influence_joints[2][0] = 99;
  EXPECT_FALSE(bad.Check(skeleton.num_joints(), &why));
  bad = mesh;
  bad.shape_basis.vertex_start.pop_back();
  EXPECT_FALSE(bad.Check(skeleton.num_joints(), &why));
  bad = mesh;
  bad.shape_basis.component[3] = kNumShapeOffsets;
  EXPECT_FALSE(bad.Check(skeleton.num_joints(), &why));
  EXPECT_NE(why.find("component " + std::to_string(kNumShapeOffsets)), std::string::npos) << why;
}

}  // namespace
}  // namespace d3p
