#include "body/makehuman.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

constexpr int kBodyVertices = 13380;  // hm08: body vertices come first, helpers after

class MakeHumanData : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto data = test::DataDir();
    if (!data || !fs::exists(*data / "makehuman/3dobjs/base.obj"))
      GTEST_SKIP() << "shared MakeHuman assets absent";
    dir_ = *data / "makehuman";
  }
  // Sum of distances along a ruler's vertex polyline, in centimetres (mesh in dm).
  static double RulerCm(const nlohmann::json& ruler, const std::vector<Eigen::Vector3d>& v) {
    double sum = 0;
    const auto& idx = ruler["vertex_indices"];
    for (size_t i = 1; i < idx.size(); ++i)
      sum += (v[idx[i].get<int>()] - v[idx[i - 1].get<int>()]).norm();
    return 10 * sum;
  }
  fs::path dir_;
};

TEST_F(MakeHumanData, BaseMeshHasTheDocumentedCounts) {
  const PolygonMesh mesh = ReadObj(dir_ / "3dobjs/base.obj");
  EXPECT_EQ(mesh.positions.size(), 19158u);
  EXPECT_EQ(mesh.texcoords.size(), 21334u);
  EXPECT_EQ(mesh.faces.size(), 18486u);
  EXPECT_EQ(mesh.groups.size(), 139u);  // 172 'g' statements; repeated names are one group
  const int body = mesh.FindGroup("body");
  ASSERT_GE(body, 0);
  int body_faces = 0;
  for (const auto& f : mesh.faces) {
    EXPECT_EQ(f.num_corners, 4);
    if (f.group != body) continue;
    ++body_faces;
    for (int k = 0; k < 4; ++k) {
      EXPECT_LT(f.positions[k], kBodyVertices);
      EXPECT_GE(f.texcoords[k], 0);
    }
  }
  EXPECT_GT(body_faces, 10000);
  // Body height, as SOURCE.md measured it: 16.66 dm.
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < kBodyVertices; ++i) {
    lo = std::min(lo, mesh.positions[i].y());
    hi = std::max(hi, mesh.positions[i].y());
  }
  EXPECT_NEAR(hi - lo, 16.66, 0.005);
}

TEST_F(MakeHumanData, RulersAndTargetsMeasureAsDocumented) {
  const PolygonMesh mesh = ReadObj(dir_ / "3dobjs/base.obj");
  const auto rulers =
      nlohmann::json::parse(ReadTextFile(dir_ / "measurement_rulers.json"))["measurements"];
  // SOURCE.md's values on the neutral mesh (cm).
  const std::map<std::string, double> expected = {{"neck-circ", 30.6}, {"waist-circ", 75.1},
                                                  {"hips-circ", 97.4}, {"thigh-circ", 52.9},
                                                  {"calf-circ", 35.6}, {"wrist-circ", 12.9}};
  int found = 0;
  for (const auto& r : rulers) {
    const auto it = expected.find(r["name"].get<std::string>());
    if (it == expected.end()) continue;
    EXPECT_NEAR(RulerCm(r, mesh.positions), it->second, 0.06)
        << it->first;  // SOURCE.md rounds to 1 mm
    ++found;
    if (it->first != "waist-circ") continue;
    // The waist's "incr" target makes the waist larger.
    std::vector<Eigen::Vector3d> moved = mesh.positions;
    const auto offsets =
        ParseMakeHumanTarget(ReadTextFile(dir_ / "targets/measure/measure-waist-circ-incr.target"),
                             "waist-incr", static_cast<int>(moved.size()));
    ASSERT_GT(offsets.size(), 100u);
    for (const VertexOffset& o : offsets) moved[o.vertex] += o.offset;
    EXPECT_GT(RulerCm(r, moved), it->second + 2.0);
  }
  EXPECT_EQ(found, 6);
}

TEST_F(MakeHumanData, SkeletonAndWeights) {
  const PolygonMesh mesh = ReadObj(dir_ / "3dobjs/base.obj");
  const int n = static_cast<int>(mesh.positions.size());
  const MakeHumanRig rig =
      ParseMakeHumanSkeleton(ReadTextFile(dir_ / "rigs/default.mhskel"), "default.mhskel", n);
  EXPECT_EQ(rig.bones.size(), 163u);
  for (size_t i = 0; i < rig.bones.size(); ++i) EXPECT_LT(rig.bones[i].parent, static_cast<int>(i));
  EXPECT_EQ(rig.bones[0].parent, -1);
  const int upperarm = rig.FindBone("upperarm01.L");
  ASSERT_GE(upperarm, 0);
  // MakeHuman's model faces +z with y up: its left (".L") arm lies at +x.
  EXPECT_GT(rig.JointPosition(rig.bones[upperarm].tail, mesh.positions).x(), 1.0);
  const MakeHumanWeights weights =
      ParseMakeHumanWeights(ReadTextFile(dir_ / "rigs/default_weights.mhw"), "w.mhw", n);
  std::vector<double> total(n, 0.0);
  for (const auto& [bone, list] : weights) {
    EXPECT_GE(rig.FindBone(bone), 0) << bone;
    for (const auto& [v, w] : list) total[v] += w;
  }
  // MakeHuman's weights are not normalised (sums 0.954-1.063 on the body) and
  // reach up to 9 bones: an importer must prune to 4 and renormalise.
  std::vector<int> influences(n, 0);
  for (const auto& [bone, list] : weights) {
    for (const auto& [v, w] : list) influences[v] += w > 0;
  }
  int over_four = 0;
  for (int i = 0; i < kBodyVertices; ++i) {
    EXPECT_GT(total[i], 0.95) << "vertex " << i;
    EXPECT_LT(total[i], 1.07) << "vertex " << i;
    over_four += influences[i] > 4;
  }
  EXPECT_GT(over_four, 1000);
}

TEST(MakeHumanReaders, BadInputNamesLineAndValue) {
  const std::string good = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\ng body\nf 1/1 2/1 3/1\n";
  ASSERT_EQ(ParseObj(good, "m.obj").faces.size(), 1u);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"v 0 0 0\nf 1 2 3\n", "out of range"},
      {"v 0 x 0\n", "x"},
      {"v 0 0\n", "expected a finite number"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 1 2\n", "more than 4"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/9 2 3\n", "texture coordinate index out of range"},
      {"bogus 1\n", "unknown OBJ statement"},
      {"v 0 0 nan\n", "nan"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      ParseObj(text, "m.obj");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("m.obj: line"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseMakeHumanTarget("5 0.1 0.2 0.3\n", "t.target", 3), Error);
  EXPECT_THROW(ParseMakeHumanTarget("1 0.1 0.2\n", "t.target", 3), Error);
  EXPECT_EQ(ParseMakeHumanTarget("# c\n1 0.1 0.2 0.3\n", "t.target", 3)[0].offset.y(), 0.2);
  EXPECT_THROW(
      ParseMakeHumanSkeleton(
          R"({"joints": {"a": [0]}, "bones": {"b": {"head": "a", "tail": "z", "parent": null}}})",
          "s", 3),
      Error);
  EXPECT_THROW(
      ParseMakeHumanSkeleton(
          R"({"joints": {"a": [0]}, "bones": {"b": {"head": "a", "tail": "a", "parent": "c"}, "c": {"head": "a", "tail": "a", "parent": "b"}}})",
          "s", 3),
      Error);
  EXPECT_THROW(ParseMakeHumanWeights(R"({"weights": {"b": [[7, 0.5]]}})", "w", 3), Error);
}

}  // namespace
}  // namespace d3p
