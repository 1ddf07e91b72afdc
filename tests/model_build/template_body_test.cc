// The template's armpit weights: diffused where trunk and arm meet, left
// alone elsewhere, the rest body unmoved.

#include "model_build/template_body.h"

#include <gtest/gtest.h>

#include <cmath>

#include "body/skeleton.h"

namespace d3p {
namespace {

// A flat strip of `n`×`n` vertices 1 cm apart, 10 cm or more left of the
// midline: the left half weighted to the
// upper spine, the right half to the left shoulder, a step between them;
// the last 5 columns to the pelvis alone.
BodyModel SteppedStrip(int n) {
  const Skeleton& skeleton = Skeleton::Default();
  const int spine = skeleton.FindJoint("spine_upper"),
            shoulder = skeleton.FindJoint("left_shoulder"), pelvis = skeleton.FindJoint("pelvis");
  BodyModel m;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      m.mesh.rest_vertices.emplace_back(0.01 * i, 0.1 + 0.01 * j, 0);  // off the midline
      std::array<int, kMaxInfluences> joints = {-1, -1, -1, -1};
      std::array<double, kMaxInfluences> weights = {0, 0, 0, 0};
      // The step's two columns blend both joints (as MakeHuman's armpit does).
      if (i >= n - 5) {
        joints[0] = pelvis, weights[0] = 1;
      } else if (i == n / 2 - 1 || i == n / 2) {
        joints[0] = spine, joints[1] = shoulder;
        weights[0] = i < n / 2 ? 0.9 : 0.1, weights[1] = 1 - weights[0];
      } else {
        joints[0] = i < n / 2 ? spine : shoulder, weights[0] = 1;
      }
      m.mesh.influence_joints.push_back(joints);
      m.mesh.influence_weights.push_back(weights);
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      m.triangles.push_back({a, a + 1, a + n + 1});
      m.triangles.push_back({a, a + n + 1, a + n});
    }
  }
  return m;
}

double ShoulderWeight(const BodyModel& m, int vertex) {
  const int shoulder = Skeleton::Default().FindJoint("left_shoulder");
  double w = 0;
  for (int k = 0; k < kMaxInfluences; ++k)
    if (m.mesh.influence_joints[vertex][k] == shoulder) w += m.mesh.influence_weights[vertex][k];
  return w;
}

TEST(SmoothTrunkArmWeights, SpreadsTheArmpitsStepAndLeavesTheRest) {
  constexpr int n = 30;
  const BodyModel before = SteppedStrip(n);
  BodyModel m = before;
  SmoothTrunkArmWeights(&m, 4, 100);
  EXPECT_EQ(m.mesh.rest_vertices, before.mesh.rest_vertices);
  std::string why;
  EXPECT_TRUE(m.mesh.Check(Skeleton::Default().num_joints(), &why)) << why;
  const int row = n / 2;
  double steepest_before = 0, steepest = 0;
  for (int i = 0; i + 1 < n - 5; ++i) {  // up to the pelvis's columns
    const int a = row * n + i;
    steepest_before = std::max(steepest_before,
                               std::abs(ShoulderWeight(before, a + 1) - ShoulderWeight(before, a)));
    steepest = std::max(steepest, std::abs(ShoulderWeight(m, a + 1) - ShoulderWeight(m, a)));
  }
  EXPECT_NEAR(steepest_before, 0.8, 1e-12);
  EXPECT_LT(steepest, 0.25);  // the 1 cm step now turns over several centimetres
  // The blend keeps the strip's symmetry (a half turn about the step's
  // middle swaps the two joints).
  EXPECT_NEAR(ShoulderWeight(m, row * n + n / 2 - 1) + ShoulderWeight(m, (n - 1 - row) * n + n / 2),
              1, 1e-9);
  // Beyond the two blended columns' four rings, nothing changed.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (std::abs(i - (n / 2 - 0.5)) < 5) continue;
      const int v = j * n + i;
      EXPECT_EQ(m.mesh.influence_joints[v], before.mesh.influence_joints[v]) << i << "," << j;
      EXPECT_EQ(m.mesh.influence_weights[v], before.mesh.influence_weights[v]) << i << "," << j;
    }
  }
}

}  // namespace
}  // namespace d3p
