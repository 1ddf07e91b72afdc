// The default model's shape space as people see it: shapes drawn from the
// learned prior and real ANSUR II subjects of both sexes, fitted, keep the
// skin within the surface aims (no folds, no shelves or boxes); the sex
// direction carries the sexes, the fit holds a sheet's sex and finds it when
// the sheet does not say.

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "body/body_evaluator.h"
#include "body/surface_quality.h"
#include "core/ansur.h"
#include "shape_from_measurements/measurements.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/shape_prior.h"
#include "shape_from_measurements/tape_sheet.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

class ShapeSpace : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) return;
    measurer_ = new BodyMeasurer(*model_);
    prior_ = new ShapePrior(LoadShapePrior());
  }
  static void TearDownTestSuite() {
    delete measurer_;
    delete prior_;
    measurer_ = nullptr;
    prior_ = nullptr;
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "needs the default model, built from the shared data (absent)";
  }
  static SurfaceQuality SurfaceOf(const BodyParameters& shape) {
    BodyEvaluator e(*model_);
    e.Evaluate(shape);
    return MeasureSurfaceQuality(*model_, e.vertices());
  }
  // Two subjects of each sex from the shared split, at a quarter and three
  // quarters of each file (in file order: no choice by result).
  static std::vector<std::pair<std::string, TapeSheet>> Subjects() {
    std::vector<std::pair<std::string, TapeSheet>> out;
    for (const auto& file : AnsurSharedFiles(*test::DataDir() / "ansur2")) {
      auto all = ReadAnsurSubjects(file);
      for (double at : {0.25, 0.75}) out.push_back(all[static_cast<size_t>(at * all.size())]);
    }
    return out;
  }

  // The worst of several surfaces, for the log.
  struct Worst {
    double max = 0, p999 = 0, turn = 0;
    void Add(const SurfaceQuality& q) {
      max = std::max(max, q.torso_and_limbs.max_degrees);
      p999 = std::max(p999, q.torso_and_limbs.p999_degrees);
      for (double t : q.section_turn_degrees) turn = std::max(turn, t);
    }
    void Print(const char* what) const {
      std::cout << what << ": worst dihedral " << max << " deg, 99.9th pct " << p999
                << " deg, section turn " << turn << " deg\n";
    }
  };

  static inline const BodyModel* model_ = nullptr;
  static inline BodyMeasurer* measurer_ = nullptr;
  static inline ShapePrior* prior_ = nullptr;
};

TEST_F(ShapeSpace, ShapesDrawnFromThePriorKeepASmoothSkin) {
  std::mt19937 rng(2222);
  Worst worst;
  for (int draw = 0; draw < 24; ++draw) {
    const Eigen::VectorXd z = prior_->Sample(rng).cwiseMax(-3.0).cwiseMin(3.0);
    const SurfaceQuality q = SurfaceOf(ShapeFromStandardised(*model_, z));
    worst.Add(q);
    std::string why;
    EXPECT_TRUE(q.Meets(SurfaceAims{}, &why)) << "draw " << draw << " (seed 2222): " << why;
  }
  worst.Print("24 shapes from the prior");
}

TEST_F(ShapeSpace, FittedSubjectsOfBothSexesKeepASmoothSkinAndTheirSex) {
  const int sex = model_->BetaIndex("sex");
  Worst worst;
  for (const auto& [id, sheet] : Subjects()) {
    SCOPED_TRACE(sheet.source);
    ASSERT_TRUE(sheet.sex.has_value()) << "the ANSUR II rows give the sex";
    const ShapeFitSummary fit = FitShape(*model_, *measurer_, sheet, *prior_, ShapeFitOptions{});
    EXPECT_TRUE(fit.IsSolutionUsable()) << fit.BriefReport();
    EXPECT_LT(fit.mean_abs_residual_mm, 8) << fit.BriefReport();
    // Held where the sheet says, exactly.
    const ShapeParameter& p = model_->beta[sex];
    EXPECT_DOUBLE_EQ(fit.shape.beta[sex], *sheet.sex == Sex::kMale ? p.male : p.female);
    const SurfaceQuality q = SurfaceOf(fit.shape);
    worst.Add(q);
    std::string why;
    EXPECT_TRUE(q.Meets(SurfaceAims{}, &why)) << why;
  }
  worst.Print("4 fitted ANSUR II subjects");
}

TEST_F(ShapeSpace, ASexNeutralFitFindsTheSex) {
  // Without the sheet's sex the fit chooses it like any direction; the
  // measurements of a woman and a man tell them apart.
  const int sex = model_->BetaIndex("sex");
  const ShapeParameter& p = model_->beta[sex];
  ShapeFitOptions options;
  options.use_sheet_sex = false;
  for (const auto& [id, sheet] : Subjects()) {
    SCOPED_TRACE(sheet.source);
    const ShapeFitSummary fit = FitShape(*model_, *measurer_, sheet, *prior_, options);
    const double maleness = (fit.shape.beta[sex] - p.female) / (p.male - p.female);
    if (*sheet.sex == Sex::kMale)
      EXPECT_GT(maleness, 0.5) << fit.BriefReport();
    else
      EXPECT_LT(maleness, 0.5) << fit.BriefReport();
  }
}

TEST_F(ShapeSpace, TheSexDirectionCarriesTheSexes) {
  // MakeHuman's man against its woman at the same bones: a flatter chest
  // with broader shoulders relative to the hips.
  const int sex = model_->BetaIndex("sex");
  const ShapeParameter& p = model_->beta[sex];
  BodyEvaluator e(*model_);
  auto measure = [&](double value) {
    BodyParameters shape;
    shape.beta[sex] = value;
    return MeasureShape(*measurer_, &e, shape);
  };
  const MeasurementVector woman = measure(p.female), man = measure(p.male);
  auto at = [](const MeasurementVector& m, const char* name) { return m[FindMeasurement(name)]; };
  EXPECT_GT(at(woman, "buttockcircumference") - at(woman, "chestcircumference"),
            at(man, "buttockcircumference") - at(man, "chestcircumference") + 20);
  EXPECT_GT(at(man, "bideltoidbreadth") / at(man, "hipbreadth"),
            at(woman, "bideltoidbreadth") / at(woman, "hipbreadth"));
  EXPECT_GT(at(man, "neckcircumference"), at(woman, "neckcircumference"));
  EXPECT_LT(p.female, 0);
  EXPECT_GT(p.male, 0);
  EXPECT_NEAR(p.male - p.female, 1, 1e-12);
}

}  // namespace
}  // namespace d3p
