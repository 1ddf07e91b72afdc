// Batch fits and the accuracy report. The report's tables against residuals
// whose means and percentiles are worked out by hand; FitSubjects on tape
// sheets measured from known shapes of the default model (cheap fit
// options): order, ids, one seed per subject whatever the thread count,
// progress once per subject, reports that agree with their own shapes, and
// the first error stopping the batch.

#include "shape_from_measurements/batch_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

// A fit whose only target is the stature, `residual` mm off, with the given
// per-subject mean residual and fit time.
SubjectFit StatureFit(const std::string& id, double residual, double mean_abs_residual,
                      double seconds) {
  SubjectFit f;
  f.id = id;
  f.fit.targets.mm[0] = 1750.0;
  f.fit.fitted[0] = 1750.0 + residual;
  f.fit.mean_abs_residual_mm = mean_abs_residual;
  f.fit.seconds = seconds;
  return f;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool HasLine(const std::vector<std::string>& lines, const std::string& line) {
  return std::find(lines.begin(), lines.end(), line) != lines.end();
}

TEST(AccuracyReport, TablesHoldMeansAndPercentilesOfTheResiduals) {
  // Stature residuals (fitted − measured): men +1, −2, +3 mm, women −4, +6.
  // Percentiles interpolate linearly between the sorted values: the 95th of
  // {1, 2, 3} is 2 + 0.9 · (3 − 2) = 2.9, of {4, 6} 4 + 0.95 · 2 = 5.9, of
  // all five {1, 2, 3, 4, 6} 4 + 0.8 · 2 = 5.6; the mean signed residual
  // of all is (1 − 2 + 3 − 4 + 6) / 5 = +0.8.
  const std::vector<SubjectFit> men = {StatureFit("m1", 1, 1, 0.5), StatureFit("m2", -2, 2, 0.5),
                                       StatureFit("m3", 3, 3, 0.5)};
  const std::vector<SubjectFit> women = {StatureFit("w1", -4, 4, 1.0), StatureFit("w2", 6, 6, 2.0)};
  const std::string report = AccuracyReport(men, women, "Made by this test.");
  const std::vector<std::string> lines = Lines(report);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], "Made by this test.");
  EXPECT_TRUE(HasLine(lines, "| stature | 2.0 | 2.9 | 5.0 | 5.9 | 3.2 | 5.6 | +0.8 |")) << report;
  // One row per measurement, in order.
  int rows = 0;
  for (int i = 0; i < kNumMeasurements; ++i) {
    const std::string start = std::string("| ") + Measurements()[i].name + " |";
    for (const std::string& line : lines) rows += line.rfind(start, 0) == 0;
  }
  EXPECT_EQ(rows, kNumMeasurements) << report;
  // Per-subject mean residuals: men {1, 2, 3}, women {4, 6}, all five; the
  // 5th, 25th, 50th, 75th and 95th percentiles, the largest, and the mean
  // fit time (0.5, 1.5 and 0.9 s).
  EXPECT_TRUE(HasLine(lines, "| men | 3 | 1.1 | 1.5 | 2.0 | 2.5 | 2.9 | 3.0 | 0.50 |")) << report;
  EXPECT_TRUE(HasLine(lines, "| women | 2 | 4.1 | 4.5 | 5.0 | 5.5 | 5.9 | 6.0 | 1.50 |")) << report;
  EXPECT_TRUE(HasLine(lines, "| all | 5 | 1.2 | 2.0 | 3.0 | 4.0 | 5.6 | 6.0 | 0.90 |")) << report;
}

TEST(AccuracyReport, ASignedBiasShowsWhereAbsoluteMeansDoNot) {
  // Everyone 2 mm too tall: absolute and signed means are both 2; half
  // too tall and half too short by 2 mm: absolute 2, signed 0.
  const std::vector<SubjectFit> tall = {StatureFit("a", 2, 2, 1), StatureFit("b", 2, 2, 1)};
  const std::vector<SubjectFit> mixed = {StatureFit("a", 2, 2, 1), StatureFit("b", -2, 2, 1)};
  EXPECT_TRUE(HasLine(Lines(AccuracyReport(tall, tall, "")),
                      "| stature | 2.0 | 2.0 | 2.0 | 2.0 | 2.0 | 2.0 | +2.0 |"));
  EXPECT_TRUE(HasLine(Lines(AccuracyReport(mixed, mixed, "")),
                      "| stature | 2.0 | 2.0 | 2.0 | 2.0 | 2.0 | 2.0 | +0.0 |"));
}

// Sheets of all 44 measurements taken on known shapes of the default model,
// fitted with a small swarm and short local stages (a fraction of a full
// fit's cost, so the batch tests stay quick).
class BatchFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) return;
    measurer_ = new BodyMeasurer(*model_);
    BodyEvaluator evaluator(*model_);
    std::mt19937 rng(41);
    std::normal_distribution<double> z(0.0, 0.5);
    for (int s = 0; s < 3; ++s) {
      BodyParameters truth;
      for (int i = 0; i < kNumBoneScales; ++i)
        truth.alpha[i] = std::clamp(z(rng), -1.5, 1.5) * model_->alpha[i].sigma;
      for (int i = 0; i < kNumShapeOffsets; ++i)
        truth.beta[i] = std::clamp(z(rng), -1.5, 1.5) * model_->beta[i].sigma;
      const MeasurementVector m = MeasureShape(*measurer_, &evaluator, truth);
      TapeSheet sheet;
      sheet.source = "subject " + std::to_string(s);
      for (int i = 0; i < kNumMeasurements; ++i) sheet.mm[i] = m[i];
      subjects_.emplace_back("s" + std::to_string(s), sheet);
    }
  }
  static void TearDownTestSuite() {
    delete measurer_;
    measurer_ = nullptr;
    subjects_.clear();
  }
  void SetUp() override {
    if (!model_)
      GTEST_SKIP() << "needs the default body model, which the build makes from the shared data "
                      "(../shared/data)";
  }
  static ShapeFitOptions CheapOptions() {
    ShapeFitOptions o;
    o.pso.swarm_size = 8;
    o.pso.max_iterations = 4;
    o.pso.stall_iterations = 4;
    o.levenberg_marquardt_iterations = 8;
    o.local_evaluations = 150;
    o.seed = 7;
    return o;
  }
  static ShapePrior Prior() {
    return ShapePrior::StandardNormal(kNumBoneScales + kNumShapeOffsets);
  }

  static inline const BodyModel* model_ = nullptr;
  static inline BodyMeasurer* measurer_ = nullptr;
  static inline std::vector<std::pair<std::string, TapeSheet>> subjects_;
};

TEST_F(BatchFit, EachSubjectIsFittedWithItsOwnSeedWhateverTheThreads) {
  const ShapePrior prior = Prior();
  const ShapeFitOptions options = CheapOptions();
  int progress = 0;
  const std::vector<SubjectFit> one =
      FitSubjects(*model_, *measurer_, subjects_, prior, options, 1, [&] { ++progress; });
  EXPECT_EQ(progress, 3);
  ASSERT_EQ(one.size(), subjects_.size());
  BodyEvaluator evaluator(*model_);
  for (size_t i = 0; i < one.size(); ++i) {
    SCOPED_TRACE("subject " + std::to_string(i));
    const auto& r = one[i].fit;
    // In the subjects' order, with their ids and sheets, seeded by index.
    EXPECT_EQ(one[i].id, subjects_[i].first);
    EXPECT_EQ(r.targets.source, subjects_[i].second.source);
    EXPECT_EQ(r.targets.mm, subjects_[i].second.mm);
    EXPECT_EQ(r.seed, options.seed + i);
    // The report agrees with its own shape: its measurements, re-taken
    // here, and its residuals against the sheet.
    const MeasurementVector again = MeasureShape(*measurer_, &evaluator, r.shape);
    double sum = 0, largest = 0;
    for (int m = 0; m < kNumMeasurements; ++m) {
      EXPECT_NEAR(r.fitted[m], again[m], 1e-9) << Measurements()[m].name;
      const double residual = std::abs(again[m] - *subjects_[i].second.mm[m]);
      sum += residual;
      largest = std::max(largest, residual);
    }
    EXPECT_NEAR(r.mean_abs_residual_mm, sum / kNumMeasurements, 1e-6);
    EXPECT_NEAR(r.max_abs_residual_mm, largest, 1e-6);
    // A shape of the model gave every value: even a short fit comes within
    // half a millimetre of them (about 0.01 mm with these options).
    EXPECT_LT(r.mean_abs_residual_mm, 0.5);
  }
  // Three threads: the same fits, to the last bit.
  progress = 0;
  const std::vector<SubjectFit> three =
      FitSubjects(*model_, *measurer_, subjects_, prior, options, 3, [&] { ++progress; });
  EXPECT_EQ(progress, 3);
  ASSERT_EQ(three.size(), one.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(three[i].id, one[i].id);
    EXPECT_EQ(three[i].fit.seed, one[i].fit.seed);
    EXPECT_EQ(three[i].fit.shape.alpha, one[i].fit.shape.alpha) << "subject " << i;
    EXPECT_EQ(three[i].fit.shape.beta, one[i].fit.shape.beta) << "subject " << i;
    EXPECT_EQ(three[i].fit.fitted, one[i].fit.fitted) << "subject " << i;
  }
  // And the same as fitting the subject alone with its seed.
  ShapeFitOptions alone = options;
  alone.seed = options.seed + 2;
  const auto direct = FitShape(*model_, *measurer_, subjects_[2].second, prior, alone);
  EXPECT_EQ(direct.shape.beta, one[2].fit.shape.beta);
  EXPECT_EQ(direct.fitted, one[2].fit.fitted);
}

TEST_F(BatchFit, TheFirstErrorStopsTheBatch) {
  // The second sheet has no measurement: its error comes out of the batch,
  // naming the sheet, and the third subject is not fitted.
  std::vector<std::pair<std::string, TapeSheet>> subjects = {
      subjects_[0], {"empty", TapeSheet{}}, subjects_[1]};
  subjects[1].second.source = "empty.json";
  int progress = 0;
  const std::string e = test::ErrorOf([&] {
    FitSubjects(*model_, *measurer_, subjects, Prior(), CheapOptions(), 0, [&] { ++progress; });
  });
  EXPECT_NE(e.find("empty.json"), std::string::npos) << e;
  EXPECT_NE(e.find("no measurement given"), std::string::npos) << e;
  EXPECT_EQ(progress, 1);  // the first subject only (one thread: a thread count below 1 means 1)
  // Nothing to fit: nothing returned, no progress.
  EXPECT_TRUE(FitSubjects(*model_, *measurer_, {}, Prior(), CheapOptions(), 4, [&] {
                ++progress;
              }).empty());
  EXPECT_EQ(progress, 1);
}

}  // namespace
}  // namespace d3p
