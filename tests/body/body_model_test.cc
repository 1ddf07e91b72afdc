// The default body model: mesh checks, charts and UVs, proportions against
// ANSUR II, Jacobians against finite differences, file round trips and bad
// files, exports. Read from the model the build made from the shared data
// (skipped where there is none; that building it gives the same bytes is
// tests/model_build/default_model_test.cc).

#include "body/body_model.h"

#include <gtest/gtest.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "body/body_evaluator.h"
#include "body/body_model_file.h"
#include "body/chart_flattening.h"
#include "body/mesh_export.h"
#include "body/mesh_topology.h"
#include "body/model_location.h"
#include "body/section_geometry.h"
#include "core/ansur.h"
#include "core/error.h"
#include "model_build/proportioning.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

const BodyModel* DefaultModel() { return test::DefaultBodyModelForTests(); }

class DefaultModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = DefaultModel();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
  }
  const BodyModel* model_ = nullptr;
};

TEST_F(DefaultModelTest, IsAClosedManifoldOfTheRightSize) {
  EXPECT_GE(model_->num_vertices(), 20000);
  EXPECT_LE(model_->num_vertices(), 30000);
  const MeshTopologySummary t = AnalyzeTopology(model_->num_vertices(), model_->triangles);
  EXPECT_TRUE(t.closed()) << t.BriefReport();
  EXPECT_TRUE(t.manifold()) << t.BriefReport();
  EXPECT_EQ(t.components, 1) << t.BriefReport();
  EXPECT_EQ(t.genus(), 0) << t.BriefReport();
}

TEST(QuadFans, FindsTheFansAndLeavesOtherTriangles) {
  // Two quads as fans round centres 6 and 7, then a lone triangle, then four
  // triangles round vertex 8 that do not close into a fan, and a fan whose
  // centre another triangle also uses.
  const Triangles triangles = {
      {0, 1, 6}, {1, 4, 6}, {4, 3, 6}, {3, 0, 6},   // quad 0 1 4 3
      {1, 2, 7}, {2, 5, 7}, {5, 4, 7}, {4, 1, 7},   // quad 1 2 5 4
      {0, 3, 9},                                    // a triangle
      {0, 1, 8}, {1, 2, 8}, {2, 5, 8}, {3, 4, 8},   // not a fan: 5 → 3 does not follow
      {0, 1, 9}, {1, 2, 9}, {2, 3, 9}, {3, 0, 9}};  // centre 9 also in the lone triangle
  const QuadFans fans = FindQuadFans(10, triangles);
  ASSERT_EQ(fans.quads.size(), 2u);
  EXPECT_EQ(fans.quads[0], (std::array<int, 4>{0, 1, 4, 3}));
  EXPECT_EQ(fans.quads[1], (std::array<int, 4>{1, 2, 5, 4}));
  EXPECT_EQ(fans.first_triangle, (std::vector<int>{0, 4}));
  const std::vector<int> expected = {0, 0, 0, 0, 1, 1, 1, 1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  EXPECT_EQ(fans.fan, expected);
  // With labels (charts), a fan whose triangles carry two is no quad.
  std::vector<std::uint8_t> labels(triangles.size(), 1);
  labels[6] = 2;
  const QuadFans labelled = FindQuadFans(10, triangles, labels);
  ASSERT_EQ(labelled.quads.size(), 1u);
  EXPECT_EQ(labelled.quads[0], (std::array<int, 4>{0, 1, 4, 3}));
  EXPECT_EQ(labelled.fan[4], -1);
}

TEST_F(DefaultModelTest, IsQuadFansAsBuilt) {
  // Every MakeHuman quad was subdivided into a fan (docs/body_model.md).
  const QuadFans fans = FindQuadFans(model_->num_vertices(), model_->triangles);
  EXPECT_EQ(4 * fans.quads.size(), model_->triangles.size());
  EXPECT_EQ(model_->num_vertices(), static_cast<int>(fans.quads.size()) + 13380);
}

TEST_F(DefaultModelTest, HasNoSelfIntersectionsAtRest) {
  const auto hits = FindSelfIntersections(model_->mesh.rest_vertices, model_->triangles, 10);
  for (const auto& [a, b] : hits) {
    ADD_FAILURE() << "charts " << int(model_->triangle_charts[a]) << " and "
                  << int(model_->triangle_charts[b]) << " intersect at "
                  << model_->mesh.rest_vertices[model_->triangles[a][0]].transpose();
  }
}

TEST_F(DefaultModelTest, FindSelfIntersectionsFindsAPlantedOne) {
  // Independent check of the search itself: push one arm vertex through the torso.
  BodyModel m = *model_;
  const int wrist = m.LandmarkVertex("left_stylion");
  m.mesh.rest_vertices[wrist] = Eigen::Vector3d(0.0, 0.0, 1.1);
  EXPECT_FALSE(FindSelfIntersections(m.mesh.rest_vertices, m.triangles).empty());
}

TEST_F(DefaultModelTest, ChartsAreSingleDisksWithFoldFreeUvs) {
  std::set<int> seen(model_->triangle_charts.begin(), model_->triangle_charts.end());
  EXPECT_EQ(seen.size(), 24u);
  // Continuous inside a chart: a vertex has one UV per chart (seams only between charts).
  std::map<std::pair<int, int>, Eigen::Vector2f> uv_of;
  int seams_inside = 0;
  for (int t = 0; t < model_->num_triangles(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto key = std::make_pair(int(model_->triangle_charts[t]), model_->triangles[t][k]);
      const auto [it, fresh] = uv_of.emplace(key, model_->corner_uvs[t][k]);
      if (!fresh && (it->second - model_->corner_uvs[t][k]).norm() > 0) ++seams_inside;
    }
  }
  EXPECT_EQ(seams_inside, 0);
  for (const ChartUvStats& s : MeasureCharts(model_->mesh.rest_vertices, model_->triangles,
                                             model_->triangle_charts, model_->corner_uvs)) {
    SCOPED_TRACE(std::string(ChartName(s.chart)));
    EXPECT_GT(s.triangles, 100);
    EXPECT_EQ(s.components, 1);
    EXPECT_EQ(s.boundary_loops, 1);
    EXPECT_EQ(s.flipped, 0);
    // Area distortion: no degenerate triangle; most within a factor of 4 of the
    // chart's mean density. Hands are the exception: five fingers on one disk
    // (docs/body_model.md reports the numbers).
    EXPECT_GT(s.area_ratio_p01, 0.0);
    EXPECT_LT(s.area_ratio_p99, 10.0);
    const bool hand = s.chart == 3 || s.chart == 4;
    EXPECT_GE(s.within_factor_4, hand ? 0.25 : 0.75);
  }
}

TEST_F(DefaultModelTest, ChartAdjacencyFollowsTheBody) {
  const auto neighbours = TriangleNeighbours(model_->num_vertices(), model_->triangles);
  std::map<int, std::set<int>> touches;
  for (int t = 0; t < model_->num_triangles(); ++t) {
    for (int n : neighbours[t])
      touches[model_->triangle_charts[t]].insert(model_->triangle_charts[n]);
  }
  // Hands touch only their own forearm charts; feet only their lower legs.
  EXPECT_EQ(touches[4], (std::set<int>{4, 19, 21}));
  EXPECT_EQ(touches[3], (std::set<int>{3, 20, 22}));
  EXPECT_EQ(touches[5], (std::set<int>{5, 12, 14}));
  EXPECT_EQ(touches[6], (std::set<int>{6, 11, 13}));
  // Left and right never touch except through the torso and head.
  for (int c : {4, 5, 8, 10, 12, 14, 15, 17, 19, 21}) {
    for (int d : touches[c])
      EXPECT_NE(d, FlippedChart(c)) << ChartName(c) << " touches " << ChartName(d);
  }
}

TEST_F(DefaultModelTest, LeftIsTheSubjectsLeftAndTheFlipMapHolds) {
  BodyEvaluator e(*model_);
  e.EvaluateKeypoints({});
  for (int k = 0; k < kNumKeypoints; ++k) {
    const std::string name(KeypointNames()[k]);
    if (name.starts_with("left_")) {
      EXPECT_GT(e.keypoints()[k].y(), 0.01) << name;
    }
    if (name.starts_with("right_")) {
      EXPECT_LT(e.keypoints()[k].y(), -0.01) << name;
    }
  }
  // Mirrored triangles carry flipped charts and equal UVs.
  const auto mirror = MirrorVertexMap(model_->mesh.rest_vertices, 1e-7);
  const auto tri_mirror = MirrorTriangleMap(model_->triangles, mirror);
  int checked = 0;
  for (int t = 0; t < model_->num_triangles(); t += 7) {
    const int m = tri_mirror[t];
    ASSERT_GE(m, 0);
    EXPECT_EQ(model_->triangle_charts[m], FlippedChart(model_->triangle_charts[t]));
    for (int k = 0; k < 3; ++k) {
      for (int q = 0; q < 3; ++q) {
        if (model_->triangles[m][q] == mirror[model_->triangles[t][k]]) {
          const int c = model_->triangle_charts[t];
          Eigen::Vector2f want = model_->corner_uvs[m][q];
          if (c == FlippedChart(c)) want.y() = 1 - want.y();  // torso: symmetric about its midline
          EXPECT_NEAR((model_->corner_uvs[t][k] - want).norm(), 0.0, 1e-5)
              << "triangle " << t << " chart " << int(model_->triangle_charts[t]) << " mirror "
              << m;
        }
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 7000);
}

double Volume(const std::vector<Eigen::Vector3d>& v,
              const std::vector<std::array<int, 3>>& triangles) {
  double s = 0;
  for (const auto& t : triangles) s += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
  return s / 6;
}

TEST_F(DefaultModelTest, SkinningHasNoSpikesOrCollapseInsideTheLimits) {
  // Twelve random poses with every joint angle uniform within its limits (seed 5).
  const Skeleton& skeleton = Skeleton::Default();
  BodyEvaluator e(*model_);
  const double rest_volume = Volume(model_->mesh.rest_vertices, model_->triangles);
  double rest_longest = 0;
  for (const auto& t : model_->triangles) {
    for (int k = 0; k < 3; ++k)
      rest_longest = std::max(
          rest_longest,
          (model_->mesh.rest_vertices[t[k]] - model_->mesh.rest_vertices[t[(k + 1) % 3]]).norm());
  }
  std::mt19937 rng(5);
  for (int trial = 0; trial < 12; ++trial) {
    BodyParameters p;
    for (int i = kNumRootDofs; i < kNumPoseDofs; ++i)
      p.pose[i] =
          std::uniform_real_distribution<double>(skeleton.lower()[i], skeleton.upper()[i])(rng);
    e.Evaluate(p);
    double longest = 0;
    std::vector<double> ratio;
    for (const auto& t : model_->triangles) {
      for (int k = 0; k < 3; ++k) {
        const double posed = (e.vertices()[t[k]] - e.vertices()[t[(k + 1) % 3]]).norm();
        longest = std::max(longest, posed);
        ratio.push_back(
            posed /
            (model_->mesh.rest_vertices[t[k]] - model_->mesh.rest_vertices[t[(k + 1) % 3]]).norm());
      }
    }
    std::sort(ratio.begin(), ratio.end());
    SCOPED_TRACE("pose " + std::to_string(trial));
    EXPECT_LT(longest, 1.5 * rest_longest);       // no spikes
    EXPECT_GT(ratio[ratio.size() / 1000], 0.25);  // no collapse (99.9% of edges)
    EXPECT_LT(ratio[ratio.size() - 1 - ratio.size() / 1000], 4.0);
    const double volume = Volume(e.vertices(), model_->triangles) / rest_volume;
    EXPECT_GT(volume, 0.85);
    EXPECT_LT(volume, 1.05);
  }
}

TEST_F(DefaultModelTest, ForearmTwistKeepsTheForearmRound) {
  // Candy-wrapper check: full pronation keeps the mid-forearm girth.
  const Skeleton& skeleton = Skeleton::Default();
  std::vector<bool> forearm(model_->triangles.size());
  for (size_t t = 0; t < forearm.size(); ++t)
    forearm[t] = model_->triangle_charts[t] == 19 || model_->triangle_charts[t] == 21;
  auto girth = [&](const PoseVector& pose) {
    BodyParameters p;
    p.pose = pose;
    BodyEvaluator e(*model_);
    e.Evaluate(p);
    const Eigen::Vector3d elbow = e.Joint(skeleton.FindJoint("left_elbow")),
                          wrist = e.Joint(skeleton.FindJoint("left_wrist"));
    return ConvexPerimeter(PlaneSection(e.vertices(), model_->triangles, forearm,
                                        0.5 * (elbow + wrist), (wrist - elbow).normalized()));
  };
  const double rest = girth(PoseVector::Zero());
  for (const double limit : {skeleton.lower()[skeleton.FindDof("left_forearm_pronation")],
                             skeleton.upper()[skeleton.FindDof("left_forearm_pronation")]}) {
    PoseVector pose = PoseVector::Zero();
    pose[skeleton.FindDof("left_forearm_pronation")] = limit;
    // Linear blending loses cos(θ/2) of the radius where two bones share a vertex
    // equally (0.77 at 80°); the default model keeps 0.85 (docs/body_model.md).
    EXPECT_GT(girth(pose) / rest, 0.8) << "pronation " << limit;
  }
  EXPECT_GT(rest, 0.15);
  EXPECT_LT(rest, 0.35);
}

TEST_F(DefaultModelTest, ShapeSpaceSpansBothSexesFirstToNinetyNinthPercentile) {
  // Within the shape fit's ±4σ box (ShapeFitOptions::bound) of the
  // parameters that set them, stature and the three trunk girths reach from
  // the women's 1st to the men's 99th percentile (and the men's 1st /
  // women's 99th). At ±3σ the buttock girth falls a little short of the
  // women's 1st percentile (docs/body_model.md, "β: shape directions").
  const std::filesystem::path ansur = *test::DataDir() / "ansur2";
  const std::vector<std::string> columns = {"stature", "chestcircumference", "waistcircumference",
                                            "buttockcircumference"};
  std::map<std::string, double> low, high;
  for (const char* file :
       {"ANSUR_II_MALE_Public.shared.csv", "ANSUR_II_FEMALE_Public.shared.csv"}) {
    const auto p1 = AnsurPercentiles(ansur / file, columns, 1),
               p99 = AnsurPercentiles(ansur / file, columns, 99);
    for (const auto& c : columns) {
      low[c] = low.count(c) ? std::min(low[c], p1.at(c)) : p1.at(c);
      high[c] = std::max(high[c], p99.at(c));
    }
  }
  const std::map<std::string, std::pair<std::vector<int>, std::vector<int>>> drivers = {
      {"stature", {{0, 1, 2, 6, 7}, {}}},
      {"chestcircumference", {{}, {0, 1, 3}}},
      {"waistcircumference", {{}, {4, 5}}},
      {"buttockcircumference", {{}, {7, 8, 9}}}};
  BodyEvaluator e(*model_);
  for (const auto& [column, params] : drivers) {
    std::map<double, double> reached;
    for (const double s : {-4.0, 4.0}) {
      BodyParameters p;
      for (int k : params.first) p.alpha[k] = s * model_->alpha[k].sigma;
      for (int k : params.second) p.beta[k] = s * model_->beta[k].sigma;
      e.Evaluate(p);
      reached[s] = ProportionMeasurements(*model_, e.vertices()).at(column);
    }
    EXPECT_LT(reached[-4.0], low[column]) << column;
    EXPECT_GT(reached[4.0], high[column]) << column;
  }
}

TEST_F(DefaultModelTest, RestPoseReproducesTheRestMesh) {
  BodyEvaluator e(*model_);
  e.Evaluate({});
  double worst = 0;
  for (int i = 0; i < model_->num_vertices(); ++i)
    worst = std::max(worst, (e.vertices()[i] - model_->mesh.rest_vertices[i]).norm());
  EXPECT_LT(worst, 1e-12);
}

TEST_F(DefaultModelTest, JacobiansMatchFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const Skeleton& skeleton = Skeleton::Default();
  BodyParameters p;
  for (int i = 0; i < kNumPoseDofs; ++i) p.pose[i] = 0.4 * u(rng);
  p.pose = skeleton.Clamp(p.pose);
  for (int i = 0; i < kNumBoneScales; ++i) p.alpha[i] = 0.05 * u(rng);
  for (int i = 0; i < kNumShapeOffsets; ++i) p.beta[i] = u(rng);
  BodyEvaluator e(*model_), f(*model_);
  e.Evaluate(p);
  const double h = 1e-6;
  auto check = [&](auto value, auto analytic, int n, auto perturb, const char* what) {
    for (int i = 0; i < n; ++i) {
      BodyParameters plus = p, minus = p;
      perturb(&plus, i, h);
      perturb(&minus, i, -h);
      f.Evaluate(plus);
      const Eigen::Vector3d vp = value(f);
      f.Evaluate(minus);
      const Eigen::Vector3d vm = value(f);
      const Eigen::Vector3d numeric = (vp - vm) / (2 * h);
      EXPECT_LT((numeric - analytic.col(i)).norm(), 1e-6 * (1 + numeric.norm()))
          << what << " column " << i;
    }
  };
  auto d_pose = [](BodyParameters* q, int i, double d) { q->pose[i] += d; };
  auto d_alpha = [](BodyParameters* q, int i, double d) { q->alpha[i] += d; };
  auto d_beta = [](BodyParameters* q, int i, double d) { q->beta[i] += d; };
  // One quantity's three Jacobians, given how to get them and its value.
  auto check_all = [&](const std::string& what, auto&& jacobians, auto&& value) {
    PoseJacobian jp;
    AlphaJacobian ja;
    BetaJacobian jb;
    jacobians(&jp, &ja, &jb);
    check(value, jp, kNumPoseDofs, d_pose, (what + "/pose").c_str());
    check(value, ja, kNumBoneScales, d_alpha, (what + "/alpha").c_str());
    check(value, jb, kNumShapeOffsets, d_beta, (what + "/beta").c_str());
  };
  for (int k : {0, 1, 4, 7, 10, 15, 17}) {
    check_all(
        "keypoint " + std::to_string(k),
        [&](auto* p, auto* a, auto* b) { e.KeypointJacobians(k, p, a, b); },
        [k](const BodyEvaluator& x) { return x.keypoints()[k]; });
  }
  for (int l : {2, 8, 12, 16}) {
    check_all(
        "limb " + std::to_string(l),
        [&](auto* p, auto* a, auto* b) { e.LimbJacobians(l, p, a, b); },
        [l](const BodyEvaluator& x) { return x.limb_directions()[l]; });
  }
  for (const char* landmark : {"bust_point", "left_radiale", "crotch", "left_mid_patella"}) {
    const int v = model_->LandmarkVertex(landmark);
    check_all(
        landmark, [&](auto* p, auto* a, auto* b) { e.VertexJacobians(v, p, a, b); },
        [v](const BodyEvaluator& x) { return x.Vertex(v); });
  }
}

TEST_F(DefaultModelTest, KeypointEvaluationAgreesWithFullEvaluation) {
  BodyParameters p;
  p.pose = Skeleton::Default().TPose();
  p.beta[2] = 1.5;
  BodyEvaluator full(*model_), fast(*model_);
  full.Evaluate(p);
  fast.EvaluateKeypoints(p);
  for (int k = 0; k < kNumKeypoints; ++k)
    EXPECT_LT((full.keypoints()[k] - fast.keypoints()[k]).norm(), 1e-12);
  for (int v : {0, 5000, 20000}) EXPECT_LT((full.vertices()[v] - fast.Vertex(v)).norm(), 1e-12);
}

TEST_F(DefaultModelTest, FileRoundTripKeepsEveryByte) {
  const std::string bytes = SerializeBodyModel(*model_);
  const BodyModel back = ParseBodyModel(bytes, "memory");
  EXPECT_EQ(SerializeBodyModel(back), bytes);
  EXPECT_EQ(back.num_vertices(), model_->num_vertices());
  EXPECT_EQ(back.landmarks.size(), model_->landmarks.size());
  test::ScratchDir dir;
  WriteBodyModel(*model_, dir / "m.d3pbody");
  EXPECT_EQ(SerializeBodyModel(ReadBodyModel(dir / "m.d3pbody")), bytes);
}

// The error ParseBodyModel gives for `bytes` as "bad.d3pbody", or "no error".
std::string ParseErrorOf(const std::string& bytes) {
  try {
    ParseBodyModel(bytes, "bad.d3pbody");
  } catch (const Error& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST_F(DefaultModelTest, CorruptOrTruncatedFilesGiveClearErrors) {
  const std::string bytes = SerializeBodyModel(*model_);
  EXPECT_NE(ParseErrorOf(bytes.substr(0, bytes.size() - 100)).find("truncated"), std::string::npos);
  EXPECT_NE(ParseErrorOf(bytes.substr(0, 30)).find("bad.d3pbody"), std::string::npos);
  EXPECT_NE(ParseErrorOf("hello").find("not a d3p body model"), std::string::npos);
  std::string flipped = bytes;
  flipped[flipped.size() - 1000] ^= 0x5a;
  EXPECT_NE(ParseErrorOf(flipped).find("checksum"), std::string::npos);
  std::string header = bytes;
  const size_t at = header.find("\"rest_vertices\"");
  ASSERT_NE(at, std::string::npos);
  header.replace(at, 15, "\"rest_verticex\"");
  EXPECT_NE(ParseErrorOf(header).find("rest_vertices"), std::string::npos) << ParseErrorOf(header);
}

TEST_F(DefaultModelTest, MeasurementOffsetsTravelWithTheModelAndAreChecked) {
  BodyModel m = *model_;
  m.measurement_offsets_mm = {{"chestbreadth", -12.5}, {"crotchlengthomphalion", 20.25}};
  m.measurement_offset_slopes_mm = {{"chestbreadth", {{"sex", -46.25}}}};
  const std::string bytes = SerializeBodyModel(m);
  const BodyModel back = ParseBodyModel(bytes, "memory");
  EXPECT_EQ(back.measurement_offsets_mm, m.measurement_offsets_mm);
  EXPECT_EQ(back.measurement_offset_slopes_mm, m.measurement_offset_slopes_mm);
  // A model without offsets writes no such fields (older files read the same).
  BodyModel plain = *model_;
  plain.measurement_offsets_mm.clear();
  plain.measurement_offset_slopes_mm.clear();
  EXPECT_EQ(SerializeBodyModel(plain).find("measurement_offset"), std::string::npos);
  // Edits of the same length, so the data that follows the header stays in place.
  const std::pair<const char*, std::string> edits[] = {
      {"-12.5", "measurement_offsets_mm.chestbreadth"},
      {"-46.25", "measurement_offset_slopes_mm.chestbreadth.sex"}};
  for (const auto& [number, field] : edits) {
    const std::string too_far = std::string("1.0e9") + (std::string(number).size() == 6 ? "9" : "");
    for (const std::string& bad : {too_far, "\"" + too_far.substr(2) + "\""}) {
      std::string edited = bytes;
      const size_t at = edited.find(number);
      ASSERT_NE(at, std::string::npos);
      edited.replace(at, bad.size(), bad);
      const std::string e = ParseErrorOf(edited);
      EXPECT_NE(e.find(field), std::string::npos) << e;
      EXPECT_NE(e.find(nlohmann::json::parse(bad).dump()), std::string::npos) << e;
    }
  }
  {
    // A slope along a β the model lacks: refused by the reader and by Check().
    std::string edited = bytes;
    const size_t at = edited.rfind("\"sex\"", edited.find("-46.25"));
    ASSERT_NE(at, std::string::npos);
    edited.replace(at, 5, "\"sez\"");
    const std::string e = ParseErrorOf(edited);
    EXPECT_NE(e.find("measurement_offset_slopes_mm.chestbreadth.sez"), std::string::npos) << e;
    BodyModel unknown = m;
    unknown.measurement_offset_slopes_mm = {{"chestbreadth", {{"sexx", 1.5}}}};
    std::string why;
    EXPECT_FALSE(unknown.Check(&why));
    EXPECT_NE(why.find("sexx"), std::string::npos) << why;
  }
  std::string why;
  m.measurement_offsets_mm["chestbreadth"] = std::nan("");
  EXPECT_FALSE(m.Check(&why));
  EXPECT_NE(why.find("chestbreadth"), std::string::npos) << why;
}

TEST_F(DefaultModelTest, ExportsCarryChartsUvsAndSkin) {
  BodyParameters p;
  p.pose = Skeleton::Default().TPose();
  BodyEvaluator e(*model_);
  e.Evaluate(p);
  const std::string obj = BodyToObj(*model_, e.vertices());
  for (int c = 1; c <= kNumCharts; ++c)
    EXPECT_NE(obj.find("\ng chart_" + std::to_string(c) + "\n"), std::string::npos) << c;
  size_t vt = 0;
  for (size_t at = obj.find("\nvt "); at != std::string::npos; at = obj.find("\nvt ", at + 1)) ++vt;
  EXPECT_EQ(vt, 3u * model_->num_triangles());
  const std::string ply = BodyToPly(*model_, e.vertices());
  EXPECT_NE(ply.find("element face " + std::to_string(model_->num_triangles())), std::string::npos);
  EXPECT_NE(ply.find("property uchar chart"), std::string::npos);
  const std::string glb = BodyToGlb(*model_, p);
  ASSERT_GT(glb.size(), 20u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  std::uint32_t length, json_length;
  std::memcpy(&length, glb.data() + 8, 4);
  std::memcpy(&json_length, glb.data() + 12, 4);
  EXPECT_EQ(length, glb.size());
  const auto gltf = nlohmann::json::parse(glb.substr(20, json_length));
  EXPECT_EQ(gltf["skins"][0]["joints"].size(), 25u);
  EXPECT_EQ(gltf["nodes"].size(), 26u);
}

TEST_F(DefaultModelTest, GltfSkinningReproducesThePosedBody) {
  // Skin the exported .glb as a viewer would (node TRS → world, × inverse
  // bind, blended by JOINTS_0/WEIGHTS_0) and compare with d3p's own posing.
  BodyParameters p;
  p.pose = Skeleton::Default().TPose();
  p.pose[Skeleton::Default().FindDof("left_elbow_flexion")] = 1.2;
  p.pose[Skeleton::Default().FindDof("right_knee_flexion")] = 0.8;
  p.pose[3] = 0.3;  // root rotation
  p.pose[0] = 0.5;  // root translation
  const std::string glb = BodyToGlb(*model_, p);
  std::uint32_t json_length;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const auto gltf = nlohmann::json::parse(glb.substr(20, json_length));
  const char* bin = glb.data() + 20 + json_length + 8;
  auto accessor = [&](int index) {
    const auto& a = gltf["accessors"][index];
    const auto& view = gltf["bufferViews"][a["bufferView"].get<int>()];
    return std::make_pair(bin + view["byteOffset"].get<size_t>(), a["count"].get<size_t>());
  };
  const int nj = Skeleton::Default().num_joints();
  std::vector<Eigen::Matrix4d> local(nj), world(nj);
  std::vector<int> parent(nj, -1);
  for (int j = 0; j < nj; ++j) {
    const auto& node = gltf["nodes"][j];
    const Eigen::Quaterniond q(node["rotation"][3].get<double>(), node["rotation"][0].get<double>(),
                               node["rotation"][1].get<double>(),
                               node["rotation"][2].get<double>());
    local[j] = Eigen::Matrix4d::Identity();
    local[j].topLeftCorner<3, 3>() = q.toRotationMatrix();
    for (int k = 0; k < 3; ++k) local[j](k, 3) = node["translation"][k].get<double>();
    if (node.contains("children")) {
      for (const auto& c : node["children"]) parent[c.get<int>()] = j;
    }
  }
  for (int j = 0; j < nj; ++j)
    world[j] =
        parent[j] < 0 ? local[j] : Eigen::Matrix4d(world[parent[j]] * local[j]);  // parents first
  const auto [pos, n] = accessor(0);
  const auto [joints, nj_count] = accessor(2);
  const auto [weights, nw] = accessor(3);
  const auto [ibm, ni] = accessor(5);
  ASSERT_EQ(nj_count, n);
  ASSERT_EQ(ni, static_cast<size_t>(nj));
  // d3p's posed body, and its bind (shaped rest) positions to find each glTF vertex's source.
  BodyEvaluator posed(*model_), rest(*model_);
  posed.Evaluate(p);
  BodyParameters shaped = p;
  shaped.pose.setZero();
  rest.Evaluate(shaped);
  Eigen::Matrix3d to_gl;
  to_gl << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  std::map<std::array<float, 3>, int> source;
  for (int i = 0; i < model_->num_vertices(); ++i) {
    const Eigen::Vector3f q = (to_gl * rest.vertices()[i]).cast<float>();
    source.emplace(std::array<float, 3>{q.x(), q.y(), q.z()}, i);
  }
  double worst = 0;
  for (size_t i = 0; i < n; i += 13) {
    float xyz[3], w[4];
    std::uint16_t jj[4];
    std::memcpy(xyz, pos + 12 * i, 12);
    std::memcpy(jj, joints + 8 * i, 8);
    std::memcpy(w, weights + 16 * i, 16);
    const auto it = source.find({xyz[0], xyz[1], xyz[2]});
    ASSERT_NE(it, source.end());
    Eigen::Vector4d v(xyz[0], xyz[1], xyz[2], 1), out = Eigen::Vector4d::Zero();
    for (int k = 0; k < 4; ++k) {
      float m[16];
      std::memcpy(m, ibm + 64 * jj[k], 64);
      const Eigen::Matrix4d inverse_bind = Eigen::Map<const Eigen::Matrix4f>(m).cast<double>();
      out += w[k] * (world[jj[k]] * inverse_bind * v);
    }
    worst = std::max(worst, (out.head<3>() - to_gl * posed.vertices()[it->second]).norm());
  }
  EXPECT_LT(worst, 1e-5);  // float storage
}

}  // namespace
}  // namespace d3p
