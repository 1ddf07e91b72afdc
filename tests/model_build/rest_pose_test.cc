#include "model_build/rest_pose.h"

#include <gtest/gtest.h>

#include <numbers>

#include "core/error.h"
#include "model_build/makehuman_import.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

constexpr double kRadToDeg = 180 / std::numbers::pi;

TEST(RestPose, MakeHumanToTheMeasurementAPose) {
  const auto data = test::DataDir();
  if (!data || !fs::exists(*data / "makehuman/3dobjs/base.obj"))
    GTEST_SKIP() << "shared MakeHuman assets absent";
  const Skeleton& skeleton = Skeleton::Default();
  const ImportedBody body = ImportMakeHumanBody(*data / "makehuman", skeleton);
  const RebasedBody rebased =
      RebaseRestPose(skeleton, body.rest, body.mesh, MeasurementAPoseDirections());
  auto joint = [&](const std::string& name) {
    return rebased.rest.joint_positions[skeleton.FindJoint(name)];
  };
  for (const std::string side : {"left_", "right_"}) {
    SCOPED_TRACE(side);
    const Eigen::Vector3d upper = joint(side + "elbow") - joint(side + "shoulder");
    const Eigen::Vector3d lower = joint(side + "wrist") - joint(side + "elbow");
    EXPECT_NEAR(std::atan2(-upper.z(), std::abs(upper.y())) * kRadToDeg, 45,
                1e-6);  // 45° below horizontal
    EXPECT_LT(std::acos(std::min(1.0, upper.normalized().dot(lower.normalized()))) * kRadToDeg,
              1e-4);                       // straight elbow
    EXPECT_LT(std::abs(upper.x()), 1e-9);  // in the frontal plane
    // Straight legs in the frontal plane, 4° out from vertical (feet a little wider than the hips).
    const double sign = side == "left_" ? 1 : -1;
    for (const char* end : {"knee", "ankle"}) {
      const Eigen::Vector3d leg = joint(side + end) - joint(side + "hip");
      EXPECT_LT(std::abs(leg.x()), 1e-9) << end;
      EXPECT_NEAR(std::atan2(sign * leg.y(), -leg.z()) * kRadToDeg, 4, 1e-6) << end;
    }
    // Bone lengths are kept.
    const int elbow = skeleton.FindJoint(side + "elbow"),
              shoulder = skeleton.FindJoint(side + "shoulder");
    EXPECT_NEAR(upper.norm(),
                (body.rest.joint_positions[elbow] - body.rest.joint_positions[shoulder]).norm(),
                1e-12);
  }
  // The rebased body is a consistent rest: skinning at θ = 0 reproduces it.
  SkinningEvaluator evaluator(skeleton, rebased.rest, rebased.mesh);
  for (int i = 0; i < rebased.mesh.num_vertices(); i += 101) {
    ASSERT_LT((evaluator.vertices()[i] - rebased.mesh.rest_vertices[i]).norm(), 1e-12);
  }
  // The torso and head did not move; hands moved at most a few decimetres.
  const int head = skeleton.FindJoint("head_top");
  EXPECT_LT((rebased.rest.joint_positions[head] - body.rest.joint_positions[head]).norm(), 1e-9);
  double max_move = 0;
  for (int i = 0; i < rebased.mesh.num_vertices(); ++i) {
    max_move =
        std::max(max_move, (rebased.mesh.rest_vertices[i] - body.mesh.rest_vertices[i]).norm());
  }
  EXPECT_LT(max_move, 0.4);
  EXPECT_THROW(
      RebaseRestPose(skeleton, body.rest, body.mesh, {{"left_elbw", Eigen::Vector3d::UnitZ()}}),
      Error);
}

}  // namespace
}  // namespace d3p
