#include "core/rigid3.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace d3p {
namespace {

Eigen::Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(Rigid3, AngleAxisRoundTripsThroughMatrixAndQuaternion) {
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    // Include tiny angles and angles near pi, where naive formulas lose precision.
    const double scale = i % 3 == 0 ? 1e-9 : (i % 3 == 1 ? 1.0 : 3.1);
    Eigen::Vector3d r = RandomVector(rng, scale);
    if (r.norm() > 3.14) r *= 3.14 / r.norm();
    EXPECT_LT((RotationMatrixToAngleAxis(AngleAxisToRotationMatrix(r)) - r).norm(),
              1e-12 * std::max(1.0, r.norm()));
    EXPECT_LT((QuaternionToAngleAxis(AngleAxisToQuaternion(r)) - r).norm(),
              1e-14 * std::max(1.0, r.norm()));
  }
}

TEST(Rigid3, MatchesRodriguesFormula) {
  const Eigen::Vector3d r(0.3, -0.5, 0.8);
  const double theta = r.norm();
  const Eigen::Matrix3d k = SkewMatrix(r / theta);
  const Eigen::Matrix3d expected =
      Eigen::Matrix3d::Identity() + std::sin(theta) * k + (1 - std::cos(theta)) * k * k;
  EXPECT_LT((AngleAxisToRotationMatrix(r) - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Rigid3, ComposeAndInverse) {
  std::mt19937 rng(3);
  const Rigid3d b_from_a = Rigid3d::FromAngleAxis(RandomVector(rng, 1), RandomVector(rng, 2));
  const Rigid3d c_from_b = Rigid3d::FromAngleAxis(RandomVector(rng, 1), RandomVector(rng, 2));
  const Eigen::Vector3d p = RandomVector(rng, 3);
  EXPECT_LT(((c_from_b * b_from_a) * p - c_from_b * (b_from_a * p)).norm(), 1e-14);
  EXPECT_LT((b_from_a.Inverse() * (b_from_a * p) - p).norm(), 1e-14);
  EXPECT_LT((b_from_a.InverseTranslation() - b_from_a.Inverse().translation).norm(), 1e-15);
}

TEST(Rigid3, RotatePointJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  for (double scale : {1e-12, 1e-6, 0.5, 2.0, 3.0}) {
    for (int i = 0; i < 20; ++i) {
      Eigen::Vector3d r = RandomVector(rng, scale);
      const Eigen::Vector3d p = RandomVector(rng, 2);
      const Eigen::Matrix3d analytic = AngleAxisRotatePointJacobian(r, p);
      Eigen::Matrix3d numeric;
      const double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d rp = r, rm = r;
        rp[k] += h;
        rm[k] -= h;
        numeric.col(k) =
            (AngleAxisToRotationMatrix(rp) * p - AngleAxisToRotationMatrix(rm) * p) / (2 * h);
      }
      EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-8) << "r = " << r.transpose();
    }
  }
}

TEST(Rigid3, LookAtPutsTheTargetOnTheOpticalAxisAndKeepsTheHorizonLevel) {
  const Eigen::Vector3d centre(3, -2, 1.5), target(0.2, 0.1, 1.0);
  const Rigid3d cam_from_world = CamFromWorldLookingAt(centre, target);
  const Eigen::Vector3d t = cam_from_world * target;
  EXPECT_LT(t.head<2>().norm(), 1e-12);
  EXPECT_NEAR(t.z(), (target - centre).norm(), 1e-12);
  EXPECT_LT((cam_from_world * centre).norm(), 1e-12);
  // Camera x (right) is horizontal; camera y (down) points below the horizon.
  const Eigen::Matrix3d world_from_cam = cam_from_world.RotationMatrix().transpose();
  EXPECT_NEAR(world_from_cam.col(0).z(), 0.0, 1e-12);
  EXPECT_LT(world_from_cam.col(1).z(), 0.0);
  EXPECT_THROW(CamFromWorldLookingAt({0, 0, 5}, {0, 0, 0}), Error);
}

TEST(Rigid3, RecognisesRotationMatrices) {
  std::string why;
  EXPECT_TRUE(IsRotationMatrix(AngleAxisToRotationMatrix({0.1, 0.2, 0.3}), 1e-9, &why));
  Eigen::Matrix3d scaled = 1.01 * Eigen::Matrix3d::Identity();
  EXPECT_FALSE(IsRotationMatrix(scaled, 1e-6, &why));
  EXPECT_NE(why.find("orthonormal"), std::string::npos);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  EXPECT_FALSE(IsRotationMatrix(reflection, 1e-6, &why));
  EXPECT_NE(why.find("reflection"), std::string::npos);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity();
  bad(0, 0) = NAN;
  EXPECT_FALSE(IsRotationMatrix(bad, 1e-6, &why));
}

}  // namespace
}  // namespace d3p
