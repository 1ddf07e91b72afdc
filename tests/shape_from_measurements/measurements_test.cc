// The 44 measurements: the tape primitive against hand-computed perimeters,
// invariance to unrelated shape directions, and each value and its drawn
// geometry recomputed from the posed mesh by the measurement's definition.

#include "shape_from_measurements/measurements.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <set>
#include <string_view>
#include <tuple>

#include "body/mesh_topology.h"
#include "body/model_location.h"
#include "body/section_geometry.h"
#include "core/ansur.h"
#include "core/error.h"
#include "model_build/proportioning.h"
#include "model_build/shape_space.h"
#include "shape_from_measurements/shape_function.h"
#include "shape_from_measurements/tape_sheet.h"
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
  for (int i = 0; i < 96; ++i)
    circle.emplace_back(0.1 * std::cos(2 * M_PI * i / 96), 0.1 * std::sin(2 * M_PI * i / 96));
  EXPECT_NEAR(ConvexPerimeter(circle), 2 * 96 * 0.1 * std::sin(M_PI / 96), 1e-12);
  // A square with a notch cut into one side: the tape bridges the notch.
  std::vector<Eigen::Vector2d> notched = {{0, 0},     {1, 0},   {1, 1}, {0.6, 1},
                                          {0.5, 0.5}, {0.4, 1}, {0, 1}};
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
    const std::vector<Eigen::Vector2d> piece(polygon.begin(),
                                             polygon.begin() + static_cast<long>(length));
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
    for (int i = 0; i < 40; ++i)
      walk.push_back(walk.back() + Eigen::Vector2d(step(rng), step(rng)));
    hull.clear();
    passed_over.clear();
    AppendPolylineHull(walk.data(), walk.size(), &hull, &scratch, &passed_over);
    // Checking only the points the hull passed over gives the same verdict.
    EXPECT_EQ(IsConvexHullOf(hull, passed_over.data(), passed_over.size()),
              IsConvexHullOf(hull, walk.data(), walk.size()))
        << "trial " << trial;
    if (IsConvexHullOf(hull, walk.data(), walk.size())) {
      EXPECT_NEAR(ConvexPerimeter(hull), ConvexPerimeter(walk), 1e-9) << "trial " << trial;
      EXPECT_NEAR(
          ConvexPerimeter(hull),
          [&] {
            double p = 0;
            for (size_t k = 0; k < hull.size(); ++k)
              p += (hull[(k + 1) % hull.size()] - hull[k]).norm();
            return p;
          }(),
          1e-9)
          << "trial " << trial;
    } else {
      ++rejected;
    }
  }
  std::cout << rejected << " of 300 self-crossing walks rejected\n";
  EXPECT_GT(rejected, 0);
  // The true hull is accepted; a hull missing a vertex is not.
  std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}},
                               points = {{0.5, 0.5}, {1, 1}, {0, 0}, {1.2, 0.5}};
  EXPECT_TRUE(IsConvexHullOf(square, square.data(), square.size()));
  EXPECT_FALSE(IsConvexHullOf(square, points.data(), points.size()));
  // Nor a polygon that winds twice, or turns right.
  std::vector<Eigen::Vector2d> twice, bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  for (int i = 0; i < 10; ++i)
    twice.emplace_back(std::cos(4 * M_PI * i / 10), std::sin(4 * M_PI * i / 10));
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
    for (size_t k = 1; k < touched.size(); ++k)
      l += (path[touched[k]] - path[touched[k - 1]]).norm();
    return l;
  };
  const std::vector<Eigen::Vector2d> notch = {{0, 0}, {1, 0}, {1.5, -0.5}, {2, 0}, {3, 0}},
                                     bump = {{0, 0}, {1, 0}, {1.5, 0.5}, {2, 0}, {3, 0}};
  EXPECT_NEAR(length(notch, {1.5, -5}), 3.0, 1e-12);
  EXPECT_NEAR(length(bump, {1.5, -5}), 2 * std::sqrt(2.5),
              1e-12);  // over the bump, clear of its feet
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
  for (const auto& [name, mm] : AnsurMeanLandmarkHeights())
    EXPECT_NEAR(mm, means.at(name), 0.05) << name;
  EXPECT_NEAR(AnsurMeanHeightRatio("iliocristaleheight"),
              means.at("iliocristaleheight") / means.at("stature"), 1e-4);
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
  MeasurementVector Measure(const BodyParameters& p,
                            std::array<MeasurementGeometry, kNumMeasurements>* g = nullptr) {
    BodyEvaluator e(*model_);
    return MeasureShape(*measurer_, &e, p, g);
  }
  static inline const BodyModel* model_ = nullptr;
  static inline BodyMeasurer* measurer_ = nullptr;
};

TEST_F(DefaultModelMeasurements, TheMeanBodyKeepsItsProportioningMeasurements) {
  // The build proportions the template on these (model_build/proportioning.h)
  // with the same primitives, but those girths cut every triangle, the
  // quads' centres included (which the test below bounds at 0.8%).
  const MeasurementVector m = Measure({});
  const std::map<std::string, double> reference =
      ProportionMeasurements(*model_, model_->mesh.rest_vertices);
  for (const char* name :
       {"stature", "crotchheight", "acromialheight", "biacromialbreadth", "sleeveoutseam"}) {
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
  // (model_build/population_centre.h): at α = β = 0 the body measures as the
  // survey's mean person (the aim: 2.5 mm on average).
  const TapeSheet means = AnsurMeanSheet(*test::DataDir() / "ansur2");
  const MeasurementVector m = Measure({});
  double sum = 0;
  for (int i = 0; i < kNumMeasurements; ++i) {
    const double d = m[i] - *means.mm[i];
    sum += std::abs(d);
    EXPECT_LT(std::abs(d), 10.0) << Measurements()[i].name << ": " << m[i]
                                 << " mm against the mean " << *means.mm[i];
  }
  std::cout << "mean body against the ANSUR II means: " << sum / kNumMeasurements
            << " mm mean absolute difference\n";
  EXPECT_LT(sum / kNumMeasurements, 2.5);
}

TEST_F(DefaultModelMeasurements, AModelsOffsetsAreAddedToItsReadings) {
  BodyModel plain_model = *model_;
  plain_model.measurement_offsets_mm.clear();
  plain_model.measurement_offset_slopes_mm.clear();
  BodyModel m = plain_model;
  m.measurement_offsets_mm = {{"chestbreadth", -50.5}, {"verticaltrunkcircumferenceusa", 99.75}};
  m.measurement_offset_slopes_mm = {
      {"chestbreadth", {{"sex", -46.25}}},
      {"crotchlengthomphalion", {{"sex", 12.0}, {"crotch_depth", 3.5}}}};
  const BodyMeasurer plain(plain_model), offset(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  const BodyParameters p = UniformShape(&rng, &u);
  const double sex = p.beta[m.BetaIndex("sex")], crotch = p.beta[m.BetaIndex("crotch_depth")];
  ASSERT_GT(std::abs(sex), 0.05);
  BodyEvaluator e(*model_);
  const MeasurementVector read_plain = MeasureShape(plain, &e, p);
  const MeasurementVector read = MeasureShape(offset, &e, p);
  for (int i = 0; i < kNumMeasurements; ++i) {
    const double want = i == FindMeasurement("chestbreadth") ? -50.5 - 46.25 * sex
                        : i == FindMeasurement("verticaltrunkcircumferenceusa") ? 99.75
                        : i == FindMeasurement("crotchlengthomphalion") ? 12.0 * sex + 3.5 * crotch
                                                                        : 0;
    EXPECT_NEAR(read[i] - read_plain[i], want, 1e-9) << Measurements()[i].name;
  }
  // The fit's path (only the required vertices posed) reads the same.
  ShapeMeasurementFunction f(m, offset);
  const MeasurementVector fitted = f(p);
  for (int i = 0; i < kNumMeasurements; ++i)
    EXPECT_NEAR(fitted[i], read[i], 1e-9) << Measurements()[i].name;
  m.measurement_offsets_mm = {{"tallness", 3}};
  try {
    BodyMeasurer bad(m);
    ADD_FAILURE() << "an unknown measurement was accepted";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("measurement_offsets_mm.tallness"), std::string::npos)
        << err.what();
  }
}

TEST_F(DefaultModelMeasurements, TheFitsQuickPathServesBothSexes) {
  // The fit holds the sex at a woman's or a man's value for every sheet that
  // gives it; the measuring bands reach those bodies' sections, so shapes
  // about either read only the required vertices, and read them as the
  // whole body does.
  const int sex = model_->SexDirection();
  ASSERT_GE(sex, 0);
  ShapeMeasurementFunction f(*model_, *measurer_);
  BodyEvaluator e(*model_);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double value : {model_->beta[sex].female, model_->beta[sex].male}) {
    for (int draw = 0; draw < 12; ++draw) {
      BodyParameters p = UniformShape(&rng, &u);
      p.beta[sex] = value;
      f.PoseRequired(p);
      MeasurementVector quick;
      ASSERT_TRUE(f.MeasurePosed(&quick)) << "sex " << value << ", draw " << draw << " (seed 17)";
      const MeasurementVector full = MeasureShape(*measurer_, &e, p);
      for (int i = 0; i < kNumMeasurements; ++i)
        EXPECT_NEAR(quick[i], full[i], 1e-9) << Measurements()[i].name;
    }
  }
}

TEST_F(DefaultModelMeasurements, AGirthIgnoresUnrelatedShapeDirections) {
  const MeasurementVector rest = Measure({});
  BodyParameters calf;
  calf.beta[FindShapeOffset("calf_girth")] = 2.0;
  const MeasurementVector more_calf = Measure(calf);
  EXPECT_GT(more_calf[FindMeasurement("calfcircumference")],
            rest[FindMeasurement("calfcircumference")] + 10);
  for (const char* name :
       {"headcircumference", "neckcircumference", "chestcircumference", "waistcircumference",
        "wristcircumference", "stature", "biacromialbreadth", "sleeveoutseam"}) {
    EXPECT_EQ(more_calf[FindMeasurement(name)], rest[FindMeasurement(name)]) << name;
  }
  BodyParameters forearm;
  forearm.alpha[FindBoneScale("forearm")] = 1.0;
  const MeasurementVector longer = Measure(forearm);
  EXPECT_GT(longer[FindMeasurement("radialestylionlength")],
            rest[FindMeasurement("radialestylionlength")] + 5);
  // (The radiale sits where elbow and forearm blend, so acromion-radiale moves too.)
  for (const char* name :
       {"stature", "crotchheight", "chestcircumference", "shoulderlength", "calfcircumference"}) {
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
    for (int i = 0; i < kNumMeasurements; ++i)
      EXPECT_NEAR(a[i], b[i], 1e-9 * b[i]) << Measurements()[i].name << ", trial " << trial;
  }
}

// The horizontal girths the tests check against whole sections, with their charts.
struct ChartGirth {
  const char* name;
  std::vector<int> charts;
};
const std::vector<ChartGirth>& HorizontalChartGirths() {
  static const std::vector<ChartGirth> girths = {{"chestcircumference", {1, 2}},
                                                 {"waistcircumference", {1, 2}},
                                                 {"shouldercircumference", {1, 2, 15, 16, 17, 18}},
                                                 {"thighcircumference", {8, 10}},
                                                 {"calfcircumference", {12, 14}},
                                                 {"headcircumference", {23, 24}}};
  return girths;
}

// Where the horizontal plane at height z crosses the edges of `model`'s
// cells in `charts`: the quad edges of its triangle fans within one chart
// (`fans`, found with the charts as labels)
// and the edges of its other triangles, each edge once (the same edge from
// two sides rounds differently, and such near-twins can turn a monotone
// chain's hull inward).
std::vector<Eigen::Vector2d> QuadEdgeSection(const BodyModel& model, const QuadFans& fans,
                                             const std::vector<Eigen::Vector3d>& v,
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
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().unitOrthogonal(),
                        e2 = Eigen::Vector3d::UnitZ().cross(e1);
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
  const QuadFans fans =
      FindQuadFans(model_->num_vertices(), model_->triangles, model_->triangle_charts);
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
      ASSERT_FALSE(geometry[i].points.empty())
          << g.name << ", trial " << trial << ": " << m[i] << " mm";
      const double z = geometry[i].points[0].z();
      EXPECT_NEAR(m[i],
                  1000 * ConvexPerimeter(QuadEdgeSection(*model_, fans, e.vertices(), g.charts, z)),
                  1e-9 * m[i])
          << g.name << ", trial " << trial;
    }
  }
}

TEST_F(DefaultModelMeasurements, PassingTheQuadCentresByCostsATapeLittle) {
  // The sections pass by the fans' centre vertices (a third of the points
  // and half the corners fewer to cut). Their points on quad edges are
  // points of the whole triangle section, so a girth can only shrink:
  // against the hull of the section of every triangle, centres included,
  // over shapes from the fit's ±3σ box, by at most 0.8% (the default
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
      includes.back()[t] =
          std::find(g.charts.begin(), g.charts.end(), model_->triangle_charts[t]) != g.charts.end();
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
      const double all = 1000 * ConvexPerimeter(HorizontalSection(e.vertices(), model_->triangles,
                                                                  includes[j], z));
      EXPECT_LE(m[i], all + 1e-9 * all) << g.name << ", trial " << trial;
      EXPECT_GE(m[i], all * (1 - 8e-3)) << g.name << ", trial " << trial;
      largest = std::max(largest, all - m[i]);
      largest_relative = std::max(largest_relative, (all - m[i]) / all);
      sum += all - m[i];
      ++count;
    }
  }
  std::cout << "girths without the quad centres: " << sum / count
            << " mm shorter on average, at most " << largest << " mm (" << 100 * largest_relative
            << "%), than the whole triangle section\n";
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
    for (int i = 0; i < kNumMeasurements; ++i)
      EXPECT_EQ(a[i], b[i]) << Measurements()[i].name << ", trial " << trial;
  }
}

TEST_F(DefaultModelMeasurements, NoShapeInTheFitsBoxTearsTheMesh) {
  // Shapes drawn uniformly from the fit's ±4σ box, as the swarm starts,
  // stretch no edge beyond 3.5 times its rest length plus 1 cm: no direction
  // tears the mesh, as radial pushes that meet at the crotch would (the
  // thigh girth fades there; docs/body_model.md, "β: shape directions").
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
        largest = std::max(largest, (e.vertices()[a] - e.vertices()[b]).norm() -
                                        kStretch * (rest[a] - rest[b]).norm());
      }
    }
  }
  RecordProperty("largest_excess_m", std::to_string(largest));
  std::cout << "largest edge length beyond 3.5 times its rest length, over 40 shapes: "
            << 1000 * largest << " mm\n";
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
  const Eigen::Vector3d down_the_arm = (upper.back() - upper.front()).normalized(),
                        forearm = (wrist - tip).normalized();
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
  for (const char* name :
       {"stature", "waistheightomphalion", "trochanterionheight", "chestheight", "crotchheight",
        "waistbacklength", "crotchlengthomphalion", "chestcircumference", "buttockcircumference"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], rest[FindMeasurement(name)], 1e-9) << name;
  }
  // The flanks are nearly upright at the navel: its girth and breadth barely
  // change (the slab's field, smoothed over 6 cm, reaches the midline's edge).
  for (const char* name : {"waistcircumference", "waistbreadth"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], rest[FindMeasurement(name)], 6.0) << name;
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
  const Eigen::Vector3d side = *std::max_element(
      neck.begin(), neck.end(), [](const auto& a, const auto& b) { return a.y() < b.y(); });
  const Eigen::Vector3d start = g[FindMeasurement("shoulderlength")].points.front();
  EXPECT_LT((start - side).norm(), 0.012)
      << "neck side " << start.transpose() << ", the neck's lateral point " << side.transpose();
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
    for (const char* name :
         {"waistbacklength", "crotchlengthomphalion", "crotchlengthposterioromphalion"}) {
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
      EXPECT_TRUE(left == 0 || right == 0)
          << name << ": turns " << left << " left and " << right << " right";
      EXPECT_GE(m[FindMeasurement(name)], 1000 * (q.back() - q.front()).norm()) << name;
    }
  }
}

// Andrew's monotone chain: the perimeter of the points' convex hull, written
// here so that the measurer's own hull code is not what checks its values.
double MonotoneChainPerimeter(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p.size() == 2 ? 2 * (p[1] - p[0]).norm() : 0.0;
  auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  double perimeter = 0;
  for (size_t i = 0; i < hull.size(); ++i)
    perimeter += (hull[(i + 1) % hull.size()] - hull[i]).norm();
  return perimeter;
}

double PolylineLength(const std::vector<Eigen::Vector3d>& points, bool closed) {
  double length = 0;
  for (size_t k = 1; k < points.size(); ++k) length += (points[k] - points[k - 1]).norm();
  if (closed && points.size() > 2) length += (points.front() - points.back()).norm();
  return length;
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp(ab.dot(p - a) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

TEST_F(DefaultModelMeasurements, EachValueFollowsFromTheMeshByItsDefinition) {
  // Each of the 44 values and its drawn geometry recomputed here from the
  // posed mesh by the measurement's definition (docs/measurements.md), with
  // the model's named landmarks and joints and this test's own geometry
  // (floor, distances, planes, a monotone-chain hull, a whole-mesh section),
  // not with the measurer's code: heights are a landmark's z above the
  // lowest vertex, straight lengths landmark distances, girths the convex
  // perimeter of a section that lies on the skin in the definition's
  // plane, breadths and depths the extents of those sections, skin paths
  // polylines over mesh vertices between the definition's landmarks.
  BodyParameters p;
  p.alpha[0] = 0.7;
  p.beta[FindShapeOffset("waist_breadth")] = -1.0;
  std::array<MeasurementGeometry, kNumMeasurements> geometry;
  const MeasurementVector m = Measure(p, &geometry);
  BodyEvaluator evaluator(*model_);
  evaluator.Evaluate(p);  // θ = 0: the rest pose the measurements are defined in
  const std::vector<Eigen::Vector3d>& v = evaluator.vertices();
  const Skeleton& skeleton = Skeleton::Default();
  auto joint = [&](const char* name) {
    const int j = skeleton.FindJoint(name);
    EXPECT_GE(j, 0) << name;
    return evaluator.Joint(std::max(j, 0));
  };
  auto landmark = [&](const char* name) { return v[model_->LandmarkVertex(name)]; };
  // The mesh's own reading: the value less the model's reading offset.
  auto value = [&](const char* name) {
    const int i = FindMeasurement(name);
    EXPECT_GE(i, 0) << name;
    double offset = 0;
    if (auto it = model_->measurement_offsets_mm.find(name);
        it != model_->measurement_offsets_mm.end())
      offset += it->second;
    if (auto it = model_->measurement_offset_slopes_mm.find(name);
        it != model_->measurement_offset_slopes_mm.end()) {
      for (const auto& [beta, mm] : it->second) offset += mm * p.beta[model_->BetaIndex(beta)];
    }
    return m[std::max(i, 0)] - offset;
  };
  auto points = [&](const char* name) -> const std::vector<Eigen::Vector3d>& {
    return geometry[FindMeasurement(name)].points;
  };
  auto is_vertex = [&](const Eigen::Vector3d& q) {
    return std::find(v.begin(), v.end(), q) != v.end();
  };
  const double floor = std::min_element(v.begin(), v.end(), [](const auto& a, const auto& b) {
                         return a.z() < b.z();
                       })->z();
  constexpr double kMm = 1e-6;  // agreement of values computed two ways (mm)
  for (int i = 0; i < kNumMeasurements; ++i)
    ASSERT_GE(geometry[i].points.size(), 2u) << Measurements()[i].name;

  // Heights of the model's named landmarks: their z above the lowest vertex.
  const std::pair<const char*, const char*> named_heights[] = {
      {"stature", "head_vertex"},
      {"acromialheight", "left_acromion"},
      {"chestheight", "bust_point"},
      {"crotchheight", "crotch"},
      {"kneeheightmidpatella", "left_mid_patella"},
      {"lateralmalleolusheight", "left_lateral_malleolus"},
      {"waistheightomphalion", "omphalion"}};
  for (const auto& [name, mark] : named_heights) {
    EXPECT_NEAR(value(name), 1000 * (landmark(mark).z() - floor), kMm) << name;
    EXPECT_EQ(points(name).front(), landmark(mark)) << name;
  }
  // Heights of landmarks found by rules: a vertex of the mesh where the
  // definition puts it (on the midline, or on the left flank).
  struct RuleHeight {
    const char* name;
    enum { kMidline, kLeftSide } where;
  };
  for (const RuleHeight& h : {RuleHeight{"cervicaleheight", RuleHeight::kMidline},
                              RuleHeight{"suprasternaleheight", RuleHeight::kMidline},
                              RuleHeight{"axillaheight", RuleHeight::kLeftSide},
                              RuleHeight{"iliocristaleheight", RuleHeight::kLeftSide},
                              RuleHeight{"tenthribheight", RuleHeight::kLeftSide},
                              RuleHeight{"trochanterionheight", RuleHeight::kLeftSide}}) {
    const Eigen::Vector3d q = points(h.name).front();
    EXPECT_TRUE(is_vertex(q)) << h.name << " at " << q.transpose();
    EXPECT_NEAR(value(h.name), 1000 * (q.z() - floor), kMm) << h.name;
    if (h.where == RuleHeight::kLeftSide) {
      EXPECT_GT(q.y(), 0.05) << h.name;
    } else {
      EXPECT_LT(std::abs(q.y()), 0.005) << h.name;
    }
  }
  // The wrist height with the arm hanging: the acromion's height less the
  // acromion-radiale-stylion length.
  const Eigen::Vector3d acromion = landmark("left_acromion"), radiale = landmark("left_radiale"),
                        stylion = landmark("left_stylion");
  const double arm = (radiale - acromion).norm() + (stylion - radiale).norm();
  EXPECT_NEAR(value("wristheight"), 1000 * (acromion.z() - arm - floor), kMm);

  // Straight lengths between landmarks.
  EXPECT_NEAR(value("acromionradialelength"), 1000 * (radiale - acromion).norm(), kMm);
  EXPECT_NEAR(value("radialestylionlength"), 1000 * (stylion - radiale).norm(), kMm);
  EXPECT_NEAR(value("sleeveoutseam"), 1000 * arm, kMm);
  EXPECT_NEAR(value("biacromialbreadth"), 1000 * (landmark("right_acromion") - acromion).norm(),
              kMm);
  // Shoulder-elbow: from the acromion down the humerus (shoulder to elbow
  // joint) to the olecranon's tip, beyond the elbow joint.
  const Eigen::Vector3d humerus = (joint("left_elbow") - joint("left_shoulder")).normalized();
  const std::vector<Eigen::Vector3d>& upper_arm = points("shoulderelbowlength");
  ASSERT_EQ(upper_arm.size(), 2u);
  EXPECT_EQ(upper_arm.front(), acromion);
  const Eigen::Vector3d tip = upper_arm.back();
  EXPECT_LT((tip - acromion).normalized().cross(humerus).norm(), 1e-9);
  EXPECT_GT(humerus.dot(tip - acromion), humerus.dot(joint("left_elbow") - acromion));
  EXPECT_NEAR(value("shoulderelbowlength"), 1000 * (tip - acromion).norm(), kMm);

  // Girths: each loop lies in its definition's plane and on the skin (every
  // point on a mesh edge), and the value is its convex perimeter.
  std::vector<std::pair<int, int>> edges;
  for (const auto& t : model_->triangles) {
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  auto on_skin = [&](const std::vector<Eigen::Vector3d>& loop) {
    Eigen::AlignedBox3d box;
    for (const auto& q : loop) box.extend(q);
    box.min().array() -= 0.05;
    box.max().array() += 0.05;
    std::vector<std::pair<int, int>> near;
    for (const auto& [a, b] : edges) {
      if (box.contains(v[a]) || box.contains(v[b])) near.emplace_back(a, b);
    }
    int off = 0;
    for (const auto& q : loop) {
      double best = 1e300;
      for (const auto& [a, b] : near) best = std::min(best, DistanceToSegment(q, v[a], v[b]));
      off += best > 1e-7;
    }
    return off;
  };
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  auto horizontal = [&](double z) { return std::pair(Eigen::Vector3d(0, 0, z), up); };
  const Eigen::Vector3d neck = joint("neck"), neck_axis = (joint("head_top") - neck).normalized();
  const Eigen::Vector3d front = landmark("suprasternale"), back = landmark("cervicale");
  const double neck_z = front.z() + 0.35 * (landmark("nose_tip").z() - front.z());
  const std::vector<std::pair<const char*, std::pair<Eigen::Vector3d, Eigen::Vector3d>>>
      girth_planes = {
          {"headcircumference", horizontal(landmark("left_eye").z() + 0.02)},
          {"neckcircumference",
           {neck + (neck_z - neck.z()) / neck_axis.z() * neck_axis, neck_axis}},
          {"neckcircumferencebase",
           {0.5 * (front + back), (front - back).cross(Eigen::Vector3d::UnitY()).normalized()}},
          {"shouldercircumference", horizontal(acromion.z() - 0.05)},
          {"chestcircumference", horizontal(landmark("bust_point").z())},
          {"waistcircumference", horizontal(landmark("omphalion").z())},
          {"buttockcircumference", horizontal(landmark("buttock_point").z())},
          {"thighcircumference", horizontal(landmark("crotch").z() - 0.02)},
          {"lowerthighcircumference", horizontal(landmark("left_mid_patella").z() + 0.08)},
          // Calf and ankle: horizontal at levels found at rest between malleolus and knee.
          {"calfcircumference", horizontal(points("calfcircumference").front().z())},
          {"anklecircumference", horizontal(points("anklecircumference").front().z())},
          {"wristcircumference",
           {stylion, (joint("left_wrist") - joint("left_elbow")).normalized()}},
          // The vertical trunk: the plane through the crotch that holds the front-back axis.
          {"verticaltrunkcircumferenceusa",
           {landmark("crotch"),
            Eigen::Vector3d::UnitX()
                .cross(points("verticaltrunkcircumferenceusa").front() - landmark("crotch"))
                .normalized()}}};
  for (const auto& [name, plane] : girth_planes) {
    const std::vector<Eigen::Vector3d>& loop = points(name);
    EXPECT_EQ(geometry[FindMeasurement(name)].kind, MeasurementGeometry::kLoop) << name;
    const auto& [point, normal] = plane;
    double off_plane = 0;
    for (const auto& q : loop) off_plane = std::max(off_plane, std::abs(normal.dot(q - point)));
    EXPECT_LT(off_plane, 1e-9) << name;
    EXPECT_EQ(on_skin(loop), 0) << name << ": loop points off the mesh's edges";
    const Eigen::Vector3d e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
    std::vector<Eigen::Vector2d> flat;
    for (const auto& q : loop) flat.emplace_back(e1.dot(q - point), e2.dot(q - point));
    EXPECT_NEAR(value(name), 1000 * MonotoneChainPerimeter(flat), 1e-9 * value(name)) << name;
    // The loop drawn is that hull: walked in order it is as long.
    EXPECT_NEAR(value(name), 1000 * PolylineLength(loop, true), 1e-9 * value(name)) << name;
  }
  for (const char* name : {"calfcircumference", "anklecircumference"}) {
    const double z = points(name).front().z();
    EXPECT_GT(z, landmark("left_lateral_malleolus").z()) << name;
    EXPECT_LT(z, landmark("left_mid_patella").z()) << name;
  }
  for (const auto& q : points("verticaltrunkcircumferenceusa"))
    EXPECT_GE(q.z(), landmark("crotch").z() - 1e-9);

  // Breadths and depths: the side-to-side (y) or front-to-back (x) extent
  // of a girth's section, which its hull shares, drawn as a caliper of that length.
  auto extent = [&](const char* girth, int axis) {
    double lo = 1e300, hi = -1e300;
    for (const auto& q : points(girth)) {
      lo = std::min(lo, q[axis]);
      hi = std::max(hi, q[axis]);
    }
    return 1000 * (hi - lo);
  };
  const std::tuple<const char*, const char*, int> calipers[] = {
      {"bideltoidbreadth", "shouldercircumference", 1},
      {"chestbreadth", "chestcircumference", 1},
      {"chestdepth", "chestcircumference", 0},
      {"waistbreadth", "waistcircumference", 1},
      {"waistdepth", "waistcircumference", 0},
      {"buttockdepth", "buttockcircumference", 0}};
  for (const auto& [name, girth, axis] : calipers) {
    EXPECT_NEAR(value(name), extent(girth, axis), kMm) << name;
  }
  // The hip breadth has no girth: the extent of the whole mesh's section at
  // the trochanterion's height, arms and hands aside. The measurer passes
  // by the quads' centre vertices, which this section includes: it may be a
  // little narrower, never wider.
  {
    const double z = points("trochanterionheight").front().z();
    double lo = 1e300, hi = -1e300;
    for (size_t t = 0; t < model_->triangles.size(); ++t) {
      const std::string_view chart = ChartName(model_->triangle_charts[t]);
      if (chart.find("arm") != std::string_view::npos ||
          chart.find("hand") != std::string_view::npos)
        continue;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d &a = v[model_->triangles[t][k]],
                              &b = v[model_->triangles[t][(k + 1) % 3]];
        if ((a.z() < z) == (b.z() < z)) continue;
        const double y = (a + (z - a.z()) / (b.z() - a.z()) * (b - a)).y();
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
    EXPECT_LE(value("hipbreadth"), 1000 * (hi - lo) + kMm);
    EXPECT_GE(value("hipbreadth"), 1000 * (hi - lo) - 1.0);
  }
  for (const char* name : {"bideltoidbreadth", "chestbreadth", "chestdepth", "hipbreadth",
                           "waistbreadth", "waistdepth", "buttockdepth"}) {
    const std::vector<Eigen::Vector3d>& c = points(name);
    ASSERT_EQ(c.size(), 2u) << name;
    EXPECT_NEAR(1000 * (c[1] - c[0]).norm(), value(name), kMm) << name;
    const int axis = std::string_view(name).find("depth") != std::string_view::npos ? 0 : 1;
    EXPECT_NEAR(std::abs(c[1][axis] - c[0][axis]), (c[1] - c[0]).norm(), 1e-12)
        << name << ": not along its axis";
  }

  // Tapes over the skin: polylines through mesh vertices from the
  // definition's first landmark to its last, as long as they are drawn.
  auto all_vertices = [&](const std::vector<Eigen::Vector3d>& path, size_t count) {
    for (size_t k = 0; k < count; ++k) {
      if (!is_vertex(path[k])) return false;
    }
    return true;
  };
  const Eigen::Vector3d cervicale = points("cervicaleheight").front();
  {
    // Side of the neck base to the acromion.
    const std::vector<Eigen::Vector3d>& path = points("shoulderlength");
    EXPECT_TRUE(all_vertices(path, path.size()));
    EXPECT_EQ(path.back(), acromion);
    EXPECT_NEAR(value("shoulderlength"), 1000 * PolylineLength(path, false), kMm);
  }
  {
    // Cervicale over the acromion to the olecranon's tip, then to the wrist.
    const std::vector<Eigen::Vector3d>& path = points("sleevelengthspinewrist");
    ASSERT_GE(path.size(), 4u);
    EXPECT_TRUE(all_vertices(path, path.size() - 2));
    EXPECT_EQ(path.front(), cervicale);
    EXPECT_EQ(path[path.size() - 3], acromion);
    EXPECT_EQ(path[path.size() - 2], tip);
    EXPECT_NEAR(value("sleevelengthspinewrist"), 1000 * PolylineLength(path, false), kMm);
  }
  // The midline tapes, pulled taut in the sagittal plane.
  const Eigen::Vector3d omphalion = landmark("omphalion"), crotch = landmark("crotch");
  auto ends_at_the_back_waist = [&](const std::vector<Eigen::Vector3d>& path) {
    const Eigen::Vector3d& q = path.back();
    return std::abs(q.y()) < 0.005 && std::abs(q.z() - omphalion.z()) < 0.01 &&
           q.x() < omphalion.x();
  };
  for (const char* name :
       {"waistbacklength", "crotchlengthomphalion", "crotchlengthposterioromphalion"}) {
    const std::vector<Eigen::Vector3d>& path = points(name);
    EXPECT_TRUE(all_vertices(path, path.size())) << name;
    EXPECT_TRUE(ends_at_the_back_waist(path)) << name << " ends at " << path.back().transpose();
    EXPECT_NEAR(value(name), 1000 * PolylineLength(path, false), kMm) << name;
  }
  EXPECT_EQ(points("waistbacklength").front(), cervicale);
  EXPECT_EQ(points("crotchlengthomphalion").front(), omphalion);
  EXPECT_EQ(points("crotchlengthposterioromphalion").front(), crotch);
  // Through the crotch: its lowest point is the crotch's height.
  const std::vector<Eigen::Vector3d>& under = points("crotchlengthomphalion");
  const double lowest =
      std::min_element(under.begin(), under.end(), [](const auto& a, const auto& b) {
        return a.z() < b.z();
      })->z();
  EXPECT_NEAR(lowest, crotch.z(), 0.005);

  // Only a part of the mesh is read.
  EXPECT_LT(measurer_->required_vertices().size(), model_->mesh.rest_vertices.size() / 2);
}

}  // namespace
}  // namespace d3p
