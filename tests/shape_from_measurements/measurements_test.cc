// The 44 measurements: the tape primitive against hand-computed perimeters,
// invariance to unrelated shape directions, and consistency of each value
// with the geometry it draws.

#include "shape_from_measurements/measurements.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "body/anthropometry.h"
#include "body/default_model.h"
#include "body/shape_space.h"
#include "shape_from_measurements/ansur_centre.h"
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
  // Issue 3 proportioned the mean body on these with the same primitives.
  const MeasurementVector m = Measure({});
  const std::map<std::string, double> reference = ProportionMeasurements(*model_, model_->mesh.rest_vertices);
  for (const char* name : {"stature", "crotchheight", "acromialheight", "biacromialbreadth", "sleeveoutseam", "chestcircumference",
                           "waistcircumference"}) {
    EXPECT_NEAR(m[FindMeasurement(name)], reference.at(name), 0.5) << name;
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
    BodyParameters p;
    for (int i = 0; i < kNumBoneScales; ++i) p.alpha[i] = u(rng) * model_->alpha[i].sigma;
    for (int i = 0; i < kNumShapeOffsets; ++i) p.beta[i] = u(rng) * model_->beta[i].sigma;
    const MeasurementVector a = MeasureShape(*measurer_, &e, p), b = MeasureShape(wide, &e, p);
    for (int i = 0; i < kNumMeasurements; ++i) EXPECT_NEAR(a[i], b[i], 1e-9 * b[i]) << Measurements()[i].name << ", trial " << trial;
  }
}

TEST_F(DefaultModelMeasurements, NoShapeInTheFitsBoxStretchesAnEdgePastTheCutBound) {
  // The measurer skips band corners further from a plane than kEdgeStretch
  // times their longest rest edge plus kEdgeSlack: shapes drawn uniformly
  // from the fit's ±4σ box, as the swarm starts, must stretch no edge that far.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-4, 4);
  BodyEvaluator e(*model_);
  const auto& rest = model_->mesh.rest_vertices;
  double largest = 0;
  for (int trial = 0; trial < 40; ++trial) {
    BodyParameters p;
    for (int i = 0; i < kNumBoneScales; ++i) p.alpha[i] = u(rng) * model_->alpha[i].sigma;
    for (int i = 0; i < kNumShapeOffsets; ++i) p.beta[i] = u(rng) * model_->beta[i].sigma;
    e.Evaluate(p);
    for (const auto& t : model_->triangles) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        largest = std::max(largest, (e.vertices()[a] - e.vertices()[b]).norm() - BodyMeasurer::kEdgeStretch * (rest[a] - rest[b]).norm());
      }
    }
  }
  RecordProperty("largest_excess_m", std::to_string(largest));
  std::cout << "largest edge length beyond kEdgeStretch times its rest length, over 40 shapes: " << 1000 * largest << " mm\n";
  EXPECT_LT(largest, BodyMeasurer::kEdgeSlack);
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
