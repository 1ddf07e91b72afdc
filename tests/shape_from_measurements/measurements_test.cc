// The 44 measurements: the tape primitive against hand-computed perimeters,
// invariance to unrelated shape directions, and consistency of each value
// with the geometry it draws.

#include "shape_from_measurements/measurements.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <set>

#include "body/anthropometry.h"
#include "body/default_model.h"
#include "body/mesh_topology.h"
#include "body/shape_space.h"
#include "core/error.h"
#include "shape_from_measurements/ansur_centre.h"
#include "shape_from_measurements/shape_function.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

template <size_t N>
int IndexOf(const std::array<ShapeParameter, N>& table, const std::string& name) {
  for (size_t i = 0; i < N; ++i) {
    if (table[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no shape parameter " << name;
  return 0;
}
int FindShapeOffset(const std::string& name) { return IndexOf(BetaParameterTable(), name); }
int FindBoneScale(const std::string& name) { return IndexOf(AlphaParameterTable(), name); }

TEST(Tape, ConvexPerimeterIsWhatATapeGives) {
  // A regular 96-gon of radius 0.1: 2·96·r·sin(π/96).
  std::vector<Eigen::Vector2d> circle;
  for (int i = 0; i < 96; ++i) circle.emplace_back(0.1 * std::cos(2 * M_PI * i / 96), 0.1 * std::sin(2 * M_PI * i / 96));
  EXPECT_NEAR(ConvexPerimeter(circle), 2 * 96 * 0.1 * std::sin(M_PI / 96), 1e-12);
  // A square with a notch cut into one side: the tape bridges the notch.
  std::vector<Eigen::Vector2d> notched = {{0, 0}, {1, 0}, {1, 1}, {0.6, 1}, {0.5, 0.5}, {0.4, 1}, {0, 1}};
  EXPECT_NEAR(ConvexPerimeter(notched), 4.0, 1e-12);
  EXPECT_EQ(ConvexHull(notched).size(), 4u);
}

TEST(Tape, APolylinesHullNeedsNoSorting) {
  // Random simple polygons (star-shaped about the origin, radii 0.5..1, in
  // angular order, from any starting point) and open pieces of them: the
  // linear-time hull is the sorting hull, and the check accepts it.
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> radius(0.5, 1.0);
  std::vector<Eigen::Vector2d> hull, scratch;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 60;
    std::vector<Eigen::Vector2d> polygon;
    for (int i = 0; i < n; ++i) {
      const double angle = 2 * M_PI * (i + 0.5 * radius(rng)) / n, r = radius(rng);
      polygon.emplace_back(r * std::cos(angle), r * std::sin(angle));
    }
    const size_t length = trial % 2 ? polygon.size() : 2 + trial % (polygon.size() - 1);
    const std::vector<Eigen::Vector2d> piece(polygon.begin(), polygon.begin() + static_cast<long>(length));
    hull.clear();
    AppendPolylineHull(piece.data(), piece.size(), &hull, &scratch);
    EXPECT_NEAR(ConvexPerimeter(hull), ConvexPerimeter(piece), 1e-12) << "trial " << trial;
    if (hull.size() >= 3) {
      EXPECT_TRUE(IsConvexHullOf(hull, piece.data(), piece.size())) << "trial " << trial;
    }
  }
}

TEST(Tape, TheHullCheckCatchesACurveThatCrossesItself) {
  // Random polylines that wander and cross themselves: whenever the check
  // accepts the linear-time hull, it is the true hull; and it rejects some.
  // Only the points the hull passed over need checking.
  std::mt19937 rng(6);
  std::normal_distribution<double> step(0.0, 1.0);
  std::vector<Eigen::Vector2d> hull, scratch, passed_over;
  int rejected = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Eigen::Vector2d> walk = {{0, 0}};
    for (int i = 0; i < 40; ++i) walk.push_back(walk.back() + Eigen::Vector2d(step(rng), step(rng)));
    hull.clear();
    passed_over.clear();
    AppendPolylineHull(walk.data(), walk.size(), &hull, &scratch, &passed_over);
    // Checking only the points the hull passed over gives the same verdict.
    EXPECT_EQ(IsConvexHullOf(hull, passed_over.data(), passed_over.size()), IsConvexHullOf(hull, walk.data(), walk.size()))
        << "trial " << trial;
    if (IsConvexHullOf(hull, walk.data(), walk.size())) {
      EXPECT_NEAR(ConvexPerimeter(hull), ConvexPerimeter(walk), 1e-9) << "trial " << trial;
      EXPECT_NEAR(ConvexPerimeter(hull), [&] {
        double p = 0;
        for (size_t k = 0; k < hull.size(); ++k) p += (hull[(k + 1) % hull.size()] - hull[k]).norm();
        return p;
      }(), 1e-9) << "trial " << trial;
    } else {
      ++rejected;
    }
  }
  std::cout << rejected << " of 300 self-crossing walks rejected\n";
  EXPECT_GT(rejected, 0);
  // The true hull is accepted; a hull missing a vertex is not.
  std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}}, points = {{0.5, 0.5}, {1, 1}, {0, 0}, {1.2, 0.5}};
  EXPECT_TRUE(IsConvexHullOf(square, square.data(), square.size()));
  EXPECT_FALSE(IsConvexHullOf(square, points.data(), points.size()));
  // Nor a polygon that winds twice, or turns right.
  std::vector<Eigen::Vector2d> twice, bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  for (int i = 0; i < 10; ++i) twice.emplace_back(std::cos(4 * M_PI * i / 10), std::sin(4 * M_PI * i / 10));
  EXPECT_FALSE(IsConvexHullOf(twice, twice.data(), twice.size()));
  EXPECT_FALSE(IsConvexHullOf(bowtie, bowtie.data(), bowtie.size()));
}

TEST(Tape, ATautTapeBridgesHollowsNotBumps) {
  // Along y = 0 with the body below (inside at y = -5): a notch into the
  // body is bridged, a bump out of it is followed.
  auto length = [](const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& inside) {
    std::vector<size_t> touched;
    TautPath(path, inside, &touched);
    EXPECT_EQ(touched.front(), 0u);
    EXPECT_EQ(touched.back(), path.size() - 1);
    double l = 0;
    for (size_t k = 1; k < touched.size(); ++k) l += (path[touched[k]] - path[touched[k - 1]]).norm();
    return l;
  };
  const std::vector<Eigen::Vector2d> notch = {{0, 0}, {1, 0}, {1.5, -0.5}, {2, 0}, {3, 0}}, bump = {{0, 0}, {1, 0}, {1.5, 0.5}, {2, 0}, {3, 0}};
  EXPECT_NEAR(length(notch, {1.5, -5}), 3.0, 1e-12);
  EXPECT_NEAR(length(bump, {1.5, -5}), 2 * std::sqrt(2.5), 1e-12);  // over the bump, clear of its feet
  // The same paths walked the other way, and with the body on the other side.
  EXPECT_NEAR(length({notch.rbegin(), notch.rend()}, {1.5, -5}), 3.0, 1e-12);
  EXPECT_NEAR(length(notch, {1.5, 5}), 2 * std::sqrt(2.5), 1e-12);
  // Half a regular 48-gon round its centre, every third vertex pushed in by
  // a tenth: the tape runs along the chords between the others' neighbours.
  std::vector<Eigen::Vector2d> half, outer;
  for (int i = 0; i <= 24; ++i) {
    const Eigen::Vector2d u(std::cos(M_PI * i / 24), -std::sin(M_PI * i / 24));
    half.push_back((i % 3 == 1 ? 0.9 : 1.0) * u);
    if (i % 3 != 1) outer.push_back(u);
  }
  double chords = 0;
  for (size_t k = 1; k < outer.size(); ++k) chords += (outer[k] - outer[k - 1]).norm();
  EXPECT_NEAR(length(half, {0, 0}), chords, 1e-12);
  EXPECT_NEAR(length(half, {0.3, -0.2}), chords, 1e-12);  // any point inside will do
}

TEST(LandmarkHeights, TheMeanHeightRatiosAreTheSharedSplitsMeans) {
  // The landmarks without a sharp feature on the template sit at the survey's
  // mean height ratios, kept as constants: they must be the data's.
  const auto dir = test::DataDir();
  if (!dir) GTEST_SKIP() << "shared ANSUR II data absent";
  std::vector<std::string> columns;
  for (const auto& [name, mm] : AnsurMeanLandmarkHeights()) columns.emplace_back(name);
  const auto files = AnsurSharedFiles(*dir / "ansur2");
  const auto means = AnsurPooledMeans({files[0], files[1]}, columns);
  for (const auto& [name, mm] : AnsurMeanLandmarkHeights()) EXPECT_NEAR(mm, means.at(name), 0.05) << name;
  EXPECT_NEAR(AnsurMeanHeightRatio("iliocristaleheight"), means.at("iliocristaleheight") / means.at("stature"), 1e-4);
  try {
    AnsurMeanHeightRatio("waistheightomphalion");
    ADD_FAILURE() << "no error for a column without a mean height ratio";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'waistheightomphalion'"), std::string::npos) << e.what();
  }
}

TEST(Measurements, NamesFollowTheDesignOrder) {
  EXPECT_EQ(Measurements().size(), 44u);
  EXPECT_EQ(FindMeasurement("stature"), 0);
  EXPECT_EQ(FindMeasurement("buttockdepth"), 43);
  EXPECT_EQ(FindMeasurement("inseam"), -1);
  int counts[4] = {0, 0, 0, 0};
  for (const auto& m : Measurements()) ++counts[static_cast<int>(m.type)];
  EXPECT_EQ(counts[0], 14);
  EXPECT_EQ(counts[1], 13);
  EXPECT_EQ(counts[2], 9);
  EXPECT_EQ(counts[3], 8);
}

class DefaultModelMeasurements : public ::testing::Test {
 protected:
  // A shape with every α and β drawn from `u` (in σ).
  static BodyParameters UniformShape(std::mt19937* rng, std::uniform_real_distribution<double>* u) {
    BodyParameters p;
    for (int i = 0; i < kNumBoneScales; ++i) p.alpha[i] = (*u)(*rng) * model_->alpha[i].sigma;
    for (int i = 0; i < kNumShapeOffsets; ++i) p.beta[i] = (*u)(*rng) * model_->beta[i].sigma;
    return p;
  }
  static void SetUpTestSuite() {
    model_ = test::DefaultBodyModelForTests();
    if (model_) measurer_ = new BodyMeasurer(*model_);
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
  }
  MeasurementVector Measure(const BodyParameters& p, std::array<MeasurementGeometry, kNumMeasurements>* g = nullptr) {
    BodyEvaluator e(*model_);
    return MeasureShape(*measurer_, &e, p, g);
  }
  static inline const BodyModel* model_ = nullptr;
  static inline BodyMeasurer* measurer_ = nullptr;
};

TEST_F(DefaultModelMeasurements, TheMeanBodyKeepsItsProportioningMeasurements) {
  // Issue 3 proportioned the mean body on these with the same primitives,
  // but its girths cut every triangle, the quads' centres included (which
  // the test below bounds at 0.4%).
  const MeasurementVector m = Measure({});
  const std::map<std::string, double> reference = ProportionMeasurements(*model_, model_->mesh.rest_vertices);
  for (const char* name : {"stature", "crotchheight", "acromialheight", "biacromialbreadth", "sleeveoutseam"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], reference.at(name), 0.5) << name;
  }
  for (const char* name : {"chestcircumference", "waistcircumference"}) {
    EXPECT_LE(m[FindMeasurement(name)], reference.at(name)) << name;
    EXPECT_GE(m[FindMeasurement(name)], reference.at(name) * (1 - 4e-3)) << name;
  }
  for (int i = 0; i < kNumMeasurements; ++i) {
    EXPECT_GT(m[i], 20) << Measurements()[i].name;
    EXPECT_LT(m[i], 2000) << Measurements()[i].name;
  }
}

TEST_F(DefaultModelMeasurements, TheMeanBodyIsThePopulationCentre) {
  // The build bakes in the shape fit to the pooled ANSUR II means of all 44
  // (ansur_centre.h): at α = β = 0 the body measures as the survey's mean
  // person. The MakeHuman template before it missed by 20 mm on average and
  // by 150 mm at most (vertical trunk), proportioned on eight measurements.
  const TapeSheet means = AnsurMeanSheet(*test::DataDir() / "ansur2");
  const MeasurementVector m = Measure({});
  double sum = 0;
  for (int i = 0; i < kNumMeasurements; ++i) {
    const double d = m[i] - *means.mm[i];
    sum += std::abs(d);
    EXPECT_LT(std::abs(d), 30.0) << Measurements()[i].name << ": " << m[i] << " mm against the mean " << *means.mm[i];
  }
  std::cout << "mean body against the ANSUR II means: " << sum / kNumMeasurements << " mm mean absolute difference\n";
  EXPECT_LT(sum / kNumMeasurements, 5.0);
}

TEST_F(DefaultModelMeasurements, AGirthIgnoresUnrelatedShapeDirections) {
  const MeasurementVector rest = Measure({});
  BodyParameters calf;
  calf.beta[FindShapeOffset("calf_girth")] = 2.0;
  const MeasurementVector more_calf = Measure(calf);
  EXPECT_GT(more_calf[FindMeasurement("calfcircumference")], rest[FindMeasurement("calfcircumference")] + 10);
  for (const char* name : {"headcircumference", "neckcircumference", "chestcircumference", "waistcircumference", "wristcircumference",
                           "stature", "biacromialbreadth", "sleeveoutseam"}) {
    EXPECT_EQ(more_calf[FindMeasurement(name)], rest[FindMeasurement(name)]) << name;
  }
  BodyParameters forearm;
  forearm.alpha[FindBoneScale("forearm")] = 1.0;
  const MeasurementVector longer = Measure(forearm);
  EXPECT_GT(longer[FindMeasurement("radialestylionlength")], rest[FindMeasurement("radialestylionlength")] + 5);
  // (The radiale sits where elbow and forearm blend, so acromion-radiale moves too.)
  for (const char* name : {"stature", "crotchheight", "chestcircumference", "shoulderlength", "calfcircumference"}) {
    EXPECT_NEAR(longer[FindMeasurement(name)], rest[FindMeasurement(name)], 1e-9) << name;
  }
}

TEST_F(DefaultModelMeasurements, NarrowBandsMeasureWhatTheWholeMeshMeasures) {
  // Random shapes up to ±3σ in every direction: the default bands against
  // bands 20 times wider (most of the body).
  const BodyMeasurer wide(*model_, 20.0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3);
  BodyEvaluator e(*model_);
  for (int trial = 0; trial < 12; ++trial) {
    const BodyParameters p = UniformShape(&rng, &u);
    const MeasurementVector a = MeasureShape(*measurer_, &e, p), b = MeasureShape(wide, &e, p);
    for (int i = 0; i < kNumMeasurements; ++i) EXPECT_NEAR(a[i], b[i], 1e-9 * b[i]) << Measurements()[i].name << ", trial " << trial;
  }
}

// The horizontal girths the tests check against whole sections, with their charts.
struct ChartGirth {
  const char* name;
  std::vector<int> charts;
};
const std::vector<ChartGirth>& HorizontalChartGirths() {
  static const std::vector<ChartGirth> girths = {{"chestcircumference", {1, 2}}, {"waistcircumference", {1, 2}},
                                                 {"shouldercircumference", {1, 2, 15, 16, 17, 18}}, {"thighcircumference", {8, 10}},
                                                 {"calfcircumference", {12, 14}}, {"headcircumference", {23, 24}}};
  return girths;
}

// Where the horizontal plane at height z crosses the edges of `model`'s
// cells in `charts`: the quad edges of its triangle fans within one chart
// (`fans`, found with the charts as labels)
// and the edges of its other triangles, each edge once (the same edge from
// two sides rounds differently, and such near-twins can turn a monotone
// chain's hull inward).
std::vector<Eigen::Vector2d> QuadEdgeSection(const BodyModel& model, const QuadFans& fans, const std::vector<Eigen::Vector3d>& v,
                                             const std::vector<int>& charts, double z) {
  std::set<std::pair<int, int>> edges;
  for (size_t t = 0; t < model.triangles.size(); ++t) {
    if (std::find(charts.begin(), charts.end(), model.triangle_charts[t]) == charts.end()) continue;
    const int q = fans.fan[t];
    const int k = q >= 0 ? static_cast<int>(t) - fans.first_triangle[q] : 0;
    const std::vector<std::pair<int, int>> sides =
        q >= 0 ? std::vector<std::pair<int, int>>{{fans.quads[q][k], fans.quads[q][(k + 1) % 4]}}
               : std::vector<std::pair<int, int>>{{model.triangles[t][0], model.triangles[t][1]},
                                                  {model.triangles[t][1], model.triangles[t][2]},
                                                  {model.triangles[t][2], model.triangles[t][0]}};
    for (const auto& [a, b] : sides) edges.insert({std::min(a, b), std::max(a, b)});
  }
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().unitOrthogonal(), e2 = Eigen::Vector3d::UnitZ().cross(e1);
  std::vector<Eigen::Vector2d> points;
  for (const auto& [a, b] : edges) {
    const double da = v[a].z() - z, db = v[b].z() - z;
    if ((da < 0) == (db < 0)) continue;
    const Eigen::Vector3d x = v[a] + da / (da - db) * (v[b] - v[a]);
    points.emplace_back(e1.dot(x), e2.dot(x));
  }
  return points;
}

TEST_F(DefaultModelMeasurements, HorizontalGirthsAreTheHullOfTheWholeSection) {
  // The measurer follows each section's curves through a band of cells and
  // takes their hull without sorting; the truth here is the hull, by
  // sorting, of the points where the plane crosses every quad edge of the
  // girth's charts. Shapes drawn uniformly from the fit's ±4σ box, where
  // the skin can fold through itself (a curve that crosses itself), as the
  // swarm explores.
  const QuadFans fans = FindQuadFans(model_->num_vertices(), model_->triangles, model_->triangle_charts);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4, 4);
  BodyEvaluator e(*model_);
  for (int trial = 0; trial < 60; ++trial) {
    const BodyParameters p = UniformShape(&rng, &u);
    std::array<MeasurementGeometry, kNumMeasurements> geometry;
    const MeasurementVector m = MeasureShape(*measurer_, &e, p, &geometry);
    for (const ChartGirth& g : HorizontalChartGirths()) {
      const int i = FindMeasurement(g.name);
      // The whole section at the height of the measured loop, which lies in the plane.
      ASSERT_FALSE(geometry[i].points.empty()) << g.name << ", trial " << trial << ": " << m[i] << " mm";
      const double z = geometry[i].points[0].z();
      EXPECT_NEAR(m[i], 1000 * ConvexPerimeter(QuadEdgeSection(*model_, fans, e.vertices(), g.charts, z)), 1e-9 * m[i])
          << g.name << ", trial " << trial;
    }
  }
}

TEST_F(DefaultModelMeasurements, PassingTheQuadCentresByCostsATapeLittle) {
  // The sections pass by the fans' centre vertices (a third of the points
  // and half the corners fewer to cut). Their points on quad edges are
  // points of the whole triangle section, so a girth can only shrink:
  // against the hull of the section of every triangle, centres included,
  // over shapes from the fit's ±3σ box, by at most 0.4% (the default
  // model's centres stand out of their quads a little).
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-3, 3);
  BodyEvaluator e(*model_);
  double largest = 0, largest_relative = 0, sum = 0;
  int count = 0;
  std::vector<std::vector<bool>> includes;  // per girth, its charts' triangles
  for (const ChartGirth& g : HorizontalChartGirths()) {
    includes.emplace_back(model_->triangles.size());
    for (size_t t = 0; t < model_->triangles.size(); ++t) {
      includes.back()[t] = std::find(g.charts.begin(), g.charts.end(), model_->triangle_charts[t]) != g.charts.end();
    }
  }
  for (int trial = 0; trial < 20; ++trial) {
    const BodyParameters p = UniformShape(&rng, &u);
    std::array<MeasurementGeometry, kNumMeasurements> geometry;
    const MeasurementVector m = MeasureShape(*measurer_, &e, p, &geometry);
    for (size_t j = 0; j < HorizontalChartGirths().size(); ++j) {
      const ChartGirth& g = HorizontalChartGirths()[j];
      const int i = FindMeasurement(g.name);
      const double z = geometry[i].points[0].z();
      const double all = 1000 * ConvexPerimeter(HorizontalSection(e.vertices(), model_->triangles, includes[j], z));
      EXPECT_LE(m[i], all + 1e-9 * all) << g.name << ", trial " << trial;
      EXPECT_GE(m[i], all * (1 - 4e-3)) << g.name << ", trial " << trial;
      largest = std::max(largest, all - m[i]);
      largest_relative = std::max(largest_relative, (all - m[i]) / all);
      sum += all - m[i];
      ++count;
    }
  }
  std::cout << "girths without the quad centres: " << sum / count << " mm shorter on average, at most " << largest << " mm ("
            << 100 * largest_relative << "%), than the whole triangle section\n";
}

TEST_F(DefaultModelMeasurements, TheFitsFunctionMeasuresWhatTheWholeBodyMeasures) {
  // The fit poses only the vertices the bands read, and the whole body where
  // a section may leave its band: shapes from the fit's ±4σ box, many of
  // which need the whole charts for some plane, give the same values to the
  // last bit as measuring the whole body.
  ShapeMeasurementFunction f(*model_, *measurer_);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-4, 4);
  BodyEvaluator e(*model_);
  for (int trial = 0; trial < 30; ++trial) {
    const BodyParameters p = UniformShape(&rng, &u);
    const MeasurementVector a = f(p), b = MeasureShape(*measurer_, &e, p);
    for (int i = 0; i < kNumMeasurements; ++i) EXPECT_EQ(a[i], b[i]) << Measurements()[i].name << ", trial " << trial;
  }
}

TEST_F(DefaultModelMeasurements, NoShapeInTheFitsBoxTearsTheMesh) {
  // Shapes drawn uniformly from the fit's ±4σ box, as the swarm starts,
  // stretch no edge beyond 3.5 times its rest length plus 1 cm (the thigh
  // girth once tore the crotch: a 0.2 mm edge grew to 9 cm).
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-4, 4);
  BodyEvaluator e(*model_);
  const auto& rest = model_->mesh.rest_vertices;
  constexpr double kStretch = 3.5, kSlack = 0.01;
  double largest = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const BodyParameters p = UniformShape(&rng, &u);
    e.Evaluate(p);
    for (const auto& t : model_->triangles) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        largest = std::max(largest, (e.vertices()[a] - e.vertices()[b]).norm() - kStretch * (rest[a] - rest[b]).norm());
      }
    }
  }
  RecordProperty("largest_excess_m", std::to_string(largest));
  std::cout << "largest edge length beyond 3.5 times its rest length, over 40 shapes: " << 1000 * largest << " mm\n";
  EXPECT_LT(largest, kSlack);
}

TEST_F(DefaultModelMeasurements, TheSpineWristSleeveFoldsTheForearmBack) {
  // ANSUR's illustration (dimension 96) takes it with the elbow fully
  // flexed, the fist at the chin: from the olecranon's tip (where the
  // shoulder–elbow length ends, elbow at 90°) the tape runs back up the
  // folded forearm to the wrist, 30° off the upper arm.
  std::array<MeasurementGeometry, kNumMeasurements> g;
  const MeasurementVector m = Measure({}, &g);
  const std::vector<Eigen::Vector3d>& sleeve = g[FindMeasurement("sleevelengthspinewrist")].points;
  const std::vector<Eigen::Vector3d>& upper = g[FindMeasurement("shoulderelbowlength")].points;
  ASSERT_GE(sleeve.size(), 3u);
  const Eigen::Vector3d tip = sleeve[sleeve.size() - 2], wrist = sleeve.back();
  EXPECT_LT((tip - upper.back()).norm(), 1e-12);
  const Eigen::Vector3d down_the_arm = (upper.back() - upper.front()).normalized(), forearm = (wrist - tip).normalized();
  EXPECT_LT(forearm.dot(down_the_arm), -0.8);  // cos 150° = -0.87, less the olecranon's offset
  EXPECT_GT(forearm.x(), 0.3);                 // and forward
  // Its length is the forearm's, not far off the radiale-stylion length.
  const double radiale_stylion = m[FindMeasurement("radialestylionlength")];
  EXPECT_NEAR(1000 * (wrist - tip).norm(), radiale_stylion, 0.2 * radiale_stylion);
}

TEST_F(DefaultModelMeasurements, TheFlankHeightMovesTheFlanksNotTheMidline) {
  // β flank_height slides the skin of the flanks up, flat from the iliac
  // crest to the tenth rib: both landmarks (the flank's most lateral points)
  // rise by the full 2 cm per unit, while the midline's navel, back waist
  // and crotch, the trochanter and the bust stay where they were.
  const MeasurementVector rest = Measure({});
  BodyParameters up;
  up.beta[FindShapeOffset("flank_height")] = 0.5;
  const MeasurementVector m = Measure(up);
  for (const char* name : {"iliocristaleheight", "tenthribheight"}) {
    EXPECT_NEAR(m[FindMeasurement(name)] - rest[FindMeasurement(name)], 10.0, 0.5) << name;
  }
  for (const char* name : {"stature", "waistheightomphalion", "trochanterionheight", "chestheight", "crotchheight", "waistbacklength",
                           "crotchlengthomphalion", "chestcircumference", "buttockcircumference"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], rest[FindMeasurement(name)], 1e-9) << name;
  }
  // The flanks are nearly upright at the navel: its girth and breadth barely change.
  for (const char* name : {"waistcircumference", "waistbreadth"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], rest[FindMeasurement(name)], 2.0) << name;
  }
}

TEST_F(DefaultModelMeasurements, TheShoulderLengthStartsOnTheNeck) {
  // The side of the neck base is taken on the neck's own curve in the
  // neck-base plane, not wherever the shoulders reach that plane: the
  // shoulder length's first point is the neck-base girth's most lateral
  // point, to within a vertex spacing.
  std::array<MeasurementGeometry, kNumMeasurements> g;
  Measure({}, &g);
  const std::vector<Eigen::Vector3d>& neck = g[FindMeasurement("neckcircumferencebase")].points;
  const Eigen::Vector3d side = *std::max_element(neck.begin(), neck.end(), [](const auto& a, const auto& b) { return a.y() < b.y(); });
  const Eigen::Vector3d start = g[FindMeasurement("shoulderlength")].points.front();
  EXPECT_LT((start - side).norm(), 0.012) << "neck side " << start.transpose() << ", the neck's lateral point " << side.transpose();
}

TEST_F(DefaultModelMeasurements, TheMidlineTapesArePulledTaut) {
  // Waist back and crotch lengths: drawn along the back and under the
  // trunk in the sagittal plane, turning one way only (followed into the
  // lumbar hollow, the skin path turns both ways), never shorter than the
  // chord between their ends.
  BodyParameters p;
  p.beta[FindShapeOffset("buttocks")] = 2.0;  // a deeper fold under the buttocks
  for (const BodyParameters& shape : {BodyParameters{}, p}) {
    std::array<MeasurementGeometry, kNumMeasurements> g;
    const MeasurementVector m = Measure(shape, &g);
    for (const char* name : {"waistbacklength", "crotchlengthomphalion", "crotchlengthposterioromphalion"}) {
      const std::vector<Eigen::Vector3d>& q = g[FindMeasurement(name)].points;
      ASSERT_GE(q.size(), 2u) << name;
      int left = 0, right = 0;
      for (size_t k = 0; k + 2 < q.size(); ++k) {
        EXPECT_LT(std::abs(q[k].y()), 0.003) << name;
        const Eigen::Vector3d a = q[k + 1] - q[k], b = q[k + 2] - q[k + 1];
        const double turn = a.x() * b.z() - a.z() * b.x();
        left += turn > 0;
        right += turn < 0;
      }
      EXPECT_TRUE(left == 0 || right == 0) << name << ": turns " << left << " left and " << right << " right";
      EXPECT_GE(m[FindMeasurement(name)], 1000 * (q.back() - q.front()).norm()) << name;
    }
  }
}

TEST_F(DefaultModelMeasurements, EachValueIsItsOwnGeometry) {
  BodyParameters p;
  p.alpha[0] = 0.7;
  p.beta[FindShapeOffset("waist_breadth")] = -1.0;
  std::array<MeasurementGeometry, kNumMeasurements> geometry;
  const MeasurementVector m = Measure(p, &geometry);
  for (int i = 0; i < kNumMeasurements; ++i) {
    const MeasurementGeometry& g = geometry[i];
    ASSERT_GE(g.points.size(), 2u) << Measurements()[i].name;
    double length = 0;
    for (size_t k = 1; k < g.points.size(); ++k) length += (g.points[k] - g.points[k - 1]).norm();
    if (g.kind == MeasurementGeometry::kLoop) length += (g.points.front() - g.points.back()).norm();
    EXPECT_NEAR(1000 * length, m[i], 1e-6 * m[i]) << Measurements()[i].name;
  }
  // Only a part of the mesh is read.
  EXPECT_LT(measurer_->required_vertices().size(), model_->mesh.rest_vertices.size() / 2);
}

}  // namespace
}  // namespace d3p
