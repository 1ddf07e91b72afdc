#include "model_build/makehuman_import.h"

#include <gtest/gtest.h>

#include <numbers>

#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

class MakeHumanImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto data = test::DataDir();
    if (data && fs::exists(*data / "makehuman/3dobjs/base.obj")) {
      body_ = new ImportedBody(ImportMakeHumanBody(*data / "makehuman", Skeleton::Default()));
    }
  }
  static void TearDownTestSuite() {
    delete body_;
    body_ = nullptr;
  }
  void SetUp() override {
    if (!body_) GTEST_SKIP() << "shared MakeHuman assets absent";
  }
  Eigen::Vector3d Joint(const std::string& name) const {
    return body_->rest.joint_positions[skeleton_.FindJoint(name)];
  }
  static ImportedBody* body_;
  const Skeleton& skeleton_ = Skeleton::Default();
};
ImportedBody* MakeHumanImport::body_ = nullptr;

TEST_F(MakeHumanImport, MeshAndWeightsAreValid) {
  const ImportedBody& b = *body_;
  EXPECT_EQ(b.mesh.num_vertices(), 13380);
  EXPECT_GT(b.triangles.size(), 26000u);
  EXPECT_EQ(b.triangle_uvs.size(), b.triangles.size());
  std::string why;
  EXPECT_TRUE(b.mesh.Check(skeleton_.num_joints(), &why)) << why;
  EXPECT_GT(b.pruned_influences, 0);  // MakeHuman has up to 9 bones per vertex
  for (const auto& tri : b.triangles) {
    for (int v : tri) ASSERT_LT(v, 13380);
  }
}

TEST_F(MakeHumanImport, BodyFrameIsForwardLeftUpInMetres) {
  const ImportedBody& b = *body_;
  double lo = 1e9, hi = -1e9;
  for (const auto& v : b.mesh.rest_vertices) {
    lo = std::min(lo, v.z());
    hi = std::max(hi, v.z());
  }
  EXPECT_NEAR(lo, 0.0, 1e-12);              // feet on the floor
  EXPECT_NEAR(hi, 1.666, 0.001);            // 16.66 dm tall
  EXPECT_GT(Joint("left_wrist").y(), 0.3);  // the subject's left is +y
  EXPECT_LT(Joint("right_wrist").y(), -0.3);
  EXPECT_GT(Joint("left_toe").x(), Joint("left_ankle").x() + 0.03);  // feet point forward (+x)
  EXPECT_GT(Joint("head_top").z(), Joint("neck").z());
  EXPECT_GT(Joint("neck").z(), Joint("pelvis").z());
  // MakeHuman's own rest pose: arms about 50° below horizontal.
  const Eigen::Vector3d arm = Joint("left_elbow") - Joint("left_shoulder");
  const double down = std::atan2(-arm.z(), arm.y()) * 180 / std::numbers::pi;
  EXPECT_NEAR(down, 50, 5);
}

TEST_F(MakeHumanImport, PosingMovesTheRightSkin) {
  const ImportedBody& b = *body_;
  SkinningEvaluator evaluator(skeleton_, b.rest, b.mesh);
  evaluator.Evaluate(PoseVector::Zero(), BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
  for (int i = 0; i < b.mesh.num_vertices(); i += 97) {
    ASSERT_LT((evaluator.vertices()[i] - b.mesh.rest_vertices[i]).norm(), 1e-12);
  }
  PoseVector pose = PoseVector::Zero();
  pose[skeleton_.FindDof("left_knee_flexion")] = 60 * std::numbers::pi / 180;
  evaluator.Evaluate(pose, BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
  // Skin below the knee moves backward; the right leg and the head stay.
  const double knee_z = Joint("left_knee").z();
  double left_foot_dx = 0, right_foot_move = 0, head_move = 0;
  int left = 0, right = 0, head = 0;
  for (int i = 0; i < b.mesh.num_vertices(); ++i) {
    const Eigen::Vector3d& r = b.mesh.rest_vertices[i];
    const Eigen::Vector3d d = evaluator.vertices()[i] - r;
    if (r.z() < knee_z - 0.2 && r.y() > 0.05) {
      left_foot_dx += d.x();
      ++left;
    } else if (r.z() < knee_z - 0.2 && r.y() < -0.05) {
      right_foot_move += d.norm();
      ++right;
    } else if (r.z() > Joint("neck").z() + 0.05) {
      head_move += d.norm();
      ++head;
    }
  }
  ASSERT_GT(left, 100);
  EXPECT_LT(left_foot_dx / left, -0.1);
  // One right-shin vertex carries 0.002 of the left knee in MakeHuman's weights.
  EXPECT_LT(right_foot_move / right, 1e-5);
  EXPECT_LT(head_move / head, 1e-9);
}

}  // namespace
}  // namespace d3p
