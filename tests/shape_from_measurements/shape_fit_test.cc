// The fit machinery: PSO on functions with known minima and its determinism,
// EM on a known mixture, the prior file, and recovery of synthetic shapes
// from their own measurements.

#include "shape_from_measurements/shape_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "body/model_location.h"
#include "core/error.h"
#include "core/file_io.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

TEST(Pso, FindsTheMinimumOfAShiftedSphereAndRosenbrock) {
  PsoOptions o;
  o.seed = 3;
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(6, -5), hi = Eigen::VectorXd::Constant(6, 5);
  const Eigen::VectorXd c = (Eigen::VectorXd(6) << 1, -2, 0.5, 3, -1, 2).finished();
  const PsoSummary s =
      MinimizeWithPso([&](const Eigen::VectorXd& x) { return (x - c).squaredNorm(); }, lo, hi, o);
  EXPECT_LT((s.best - c).norm(), 1e-2);
  EXPECT_EQ(s.evaluations, o.swarm_size * (s.iterations + 1));
  o.max_iterations = 400;
  o.stall_iterations = 60;
  const auto rosenbrock = [](const Eigen::VectorXd& x) {
    return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
  };
  const PsoSummary r =
      MinimizeWithPso(rosenbrock, Eigen::Vector2d(-2, -2), Eigen::Vector2d(2, 2), o);
  EXPECT_LT((r.best - Eigen::Vector2d(1, 1)).norm(), 0.05);
}

TEST(Pso, TheSameSeedGivesTheSameSwarmAndOthersDiffer) {
  const auto f = [](const Eigen::VectorXd& x) {
    return std::sin(3 * x[0]) * std::cos(2 * x[1]) + 0.1 * x.squaredNorm();
  };
  PsoOptions o;
  o.max_iterations = 30;
  o.seed = 11;
  const PsoSummary a =
      MinimizeWithPso(f, Eigen::Vector3d::Constant(-3), Eigen::Vector3d::Constant(3), o);
  const PsoSummary b =
      MinimizeWithPso(f, Eigen::Vector3d::Constant(-3), Eigen::Vector3d::Constant(3), o);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best_value, b.best_value);
  o.seed = 12;
  const PsoSummary c =
      MinimizeWithPso(f, Eigen::Vector3d::Constant(-3), Eigen::Vector3d::Constant(3), o);
  EXPECT_NE(a.best, c.best);
  // The box holds.
  EXPECT_TRUE((a.best.array().abs() <= 3).all());
}

TEST(ShapePrior, EmRecoversAKnownMixtureAndTheFileRoundTrips) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 1);
  std::vector<Eigen::VectorXd> samples;
  for (int i = 0; i < 3000; ++i) {
    const bool first = i % 3 != 0;  // weights 2/3 and 1/3
    Eigen::VectorXd x(2);
    x << (first ? -3 : 4) + (first ? 0.5 : 1.0) * n(rng), (first ? 1 : -2) + 0.7 * n(rng);
    samples.push_back(x);
  }
  const ShapePrior p = ShapePrior::Fit(samples, 2, 9);
  ASSERT_EQ(p.components(), 2);
  const int a = p.means()[0][0] < 0 ? 0 : 1, b = 1 - a;
  EXPECT_NEAR(p.weights()[a], 2.0 / 3, 0.02);
  EXPECT_LT((p.means()[a] - Eigen::Vector2d(-3, 1)).norm(), 0.06);
  EXPECT_LT((p.means()[b] - Eigen::Vector2d(4, -2)).norm(), 0.1);
  EXPECT_NEAR(std::sqrt(p.covariances()[a](0, 0)), 0.5, 0.03);
  EXPECT_NEAR(std::sqrt(p.covariances()[b](1, 1)), 0.7, 0.04);
  // E_prior: about 0 at the likeliest mean, larger away from the data.
  EXPECT_NEAR(p.Energy(p.means()[a]), 0, 0.05);
  EXPECT_GT(p.Energy(Eigen::Vector2d(0.5, -0.5)), 5);
  test::ScratchDir dir;
  p.Write(dir / "prior.json");
  const ShapePrior q = ShapePrior::Read(dir / "prior.json");
  EXPECT_NEAR(q.Energy(Eigen::Vector2d(1, 1)), p.Energy(Eigen::Vector2d(1, 1)), 1e-9);
  WriteFileAtomic(
      dir / "bad.json",
      R"({"format": "d3p.shape_prior", "components": [{"weight": 1, "mean": [0, 0], "covariance": [[1, 2], [2, 1]]}]})");
  try {
    ShapePrior::Read(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("components[0].covariance"), std::string::npos)
        << e.what();
  }
}

class SyntheticShapeFit : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
  }
  const BodyModel* model_ = nullptr;
};

TEST_F(SyntheticShapeFit, ShapesDrawnFromThePriorAreRecoveredFromTheirMeasurements) {
  // The committed prior, learned from the ANSUR II split: shapes drawn from
  // it are fitted with it, as a real subject's tape sheet would be.
  const BodyMeasurer measurer(*model_);
  const ShapePrior prior =
      ShapePrior::Read(std::filesystem::path(D3P_SOURCE_DIR) / "data" / "shape_prior.json");
  BodyEvaluator evaluator(*model_), truth_evaluator(*model_);
  std::mt19937 rng(21);
  double residual_sum = 0, vertex_error_sum = 0;
  const int trials = 3;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::VectorXd z = prior.Sample(rng);
    z = z.cwiseMax(-ShapeFitOptions().bound).cwiseMin(ShapeFitOptions().bound);
    const BodyParameters truth = ShapeFromStandardised(*model_, z);
    const MeasurementVector m = MeasureShape(measurer, &truth_evaluator, truth);
    TapeSheet sheet;
    sheet.source = "synthetic " + std::to_string(trial);
    for (int i = 0; i < kNumMeasurements; ++i) sheet.mm[i] = m[i];
    ShapeFitOptions options;
    options.seed = 100 + trial;
    const ShapeFitSummary r = FitShape(*model_, measurer, sheet, prior, options);
    residual_sum += r.mean_abs_residual_mm;
    // Vertices compared standing on the same floor (measurements are taken from the floor).
    auto standing = [&](const BodyParameters& p) {
      evaluator.Evaluate(p);
      std::vector<Eigen::Vector3d> v = evaluator.vertices();
      double floor = 1e300;
      for (const auto& q : v) floor = std::min(floor, q.z());
      for (auto& q : v) q.z() -= floor;
      return v;
    };
    const std::vector<Eigen::Vector3d> fitted = standing(r.shape), expected = standing(truth);
    double vertex_error = 0;
    for (size_t i = 0; i < fitted.size(); ++i) vertex_error += (fitted[i] - expected[i]).norm();
    vertex_error_sum += 1000 * vertex_error / fitted.size();
    RecordProperty("trial_" + std::to_string(trial),
                   std::to_string(r.mean_abs_residual_mm) + " mm residual, " +
                       std::to_string(1000 * vertex_error / fitted.size()) + " mm vertices");
    std::cout << "trial " << trial << ": residual " << r.mean_abs_residual_mm
              << " mm, vertex error " << 1000 * vertex_error / fitted.size() << " mm, " << r.seconds
              << " s\n";
  }
  EXPECT_LE(residual_sum / trials, 1.0);
  EXPECT_LE(vertex_error_sum / trials, 2.0);
}

TEST_F(SyntheticShapeFit, HeldCoordinatesAndTheSheetsSexStayWhereTheyAreHeld) {
  // A copy of the default model whose sex direction is the foot size (given
  // female and male values; the model's own sex made plain). A shape
  // with that direction at the man's value is measured; the fit of its
  // sheet, which says "male", returns exactly that value and meets the
  // measurements, and the same sheet without the sex leaves it free.
  BodyModel model = *model_;
  const int own_sex = model.SexDirection();
  ASSERT_GE(own_sex, 0);
  model.beta[own_sex].female = model.beta[own_sex].male = 0;
  const int k = model.BetaIndex("foot_size");
  ShapeParameter& p = model.beta[k];
  p.female = -1.5 * p.sigma;
  p.male = 1.5 * p.sigma;
  const BodyMeasurer measurer(model);
  BodyEvaluator e(model);
  BodyParameters truth;
  truth.beta[k] = p.male;
  truth.alpha[model.AlphaIndex("thigh")] = 0.5 * model.alpha[model.AlphaIndex("thigh")].sigma;
  const MeasurementVector m = MeasureShape(measurer, &e, truth);
  TapeSheet sheet;
  sheet.source = "synthetic man";
  for (int i = 0; i < kNumMeasurements; ++i) sheet.mm[i] = m[i];
  sheet.sex = Sex::kMale;
  ShapeFitOptions options;
  options.seed = 3;
  const ShapePrior prior = ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets);
  const auto held = FixedCoordinates(model, sheet, options);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_DOUBLE_EQ(held.at(kNumBoneScales + k), 1.5);
  const ShapeFitSummary fit = FitShape(model, measurer, sheet, prior, options);
  EXPECT_DOUBLE_EQ(fit.shape.beta[k], p.male);
  EXPECT_LT(fit.mean_abs_residual_mm, 0.5) << fit.BriefReport();
  // A woman's sheet holds the woman's value, whatever the measurements say.
  sheet.sex = Sex::kFemale;
  EXPECT_DOUBLE_EQ(FitShape(model, measurer, sheet, prior, options).shape.beta[k], p.female);
  // Sex-neutral: nothing held; any coordinate can be held by index instead.
  options.use_sheet_sex = false;
  EXPECT_TRUE(FixedCoordinates(model, sheet, options).empty());
  options.fixed[model.AlphaIndex("thigh")] = 0.5;
  const ShapeFitSummary thigh = FitShape(model, measurer, sheet, prior, options);
  EXPECT_DOUBLE_EQ(thigh.shape.alpha[model.AlphaIndex("thigh")],
                   truth.alpha[model.AlphaIndex("thigh")]);
  // Out of the box is refused by the options' check.
  options.fixed[0] = 9;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("fixed"), std::string::npos) << why;
  // The default model itself holds its own sex direction at the sheet's (a woman's) value.
  const auto own = FixedCoordinates(*model_, sheet, ShapeFitOptions{});
  ASSERT_EQ(own.size(), 1u);
  const ShapeParameter& sex = model_->beta[own_sex];
  EXPECT_DOUBLE_EQ(own.at(kNumBoneScales + own_sex), sex.female / sex.sigma);
}

}  // namespace
}  // namespace d3p
