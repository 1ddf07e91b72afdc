// The default model's build, centred on the ANSUR II means by a shape fit,
// is deterministic: building it again gives the bytes the build installed.

#include "model_build/default_model.h"

#include <gtest/gtest.h>

#include "body/body_model.h"
#include "body/body_model_file.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

TEST(DefaultModel, BuildingTheDefaultModelTwiceGivesIdenticalBytes) {
  const BodyModel* built = test::DefaultBodyModelForTests();
  if (!built) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
  DefaultModelOptions options;
  options.data_dir = *test::DataDir();
  DefaultModelSummary report;
  const BodyModel again = BuildDefaultBodyModel(options, &report);
  const ShapeFitSummary& last = report.last_centre_fit;
  EXPECT_EQ(SerializeBodyModel(again), SerializeBodyModel(*built));
  // The last round only mends what the earlier rounds' bakes moved.
  EXPECT_LT(last.mean_abs_residual_mm, 5.0);
  EXPECT_GT(report.centre.beta.cwiseAbs().maxCoeff(), 0.1);
  // The surface: MakeHuman's smoothed targets fold nowhere, and the baked,
  // centred body and each of its shape directions alone (the sex at its
  // female and male values) meet the aims.
  EXPECT_EQ(report.template_quality.FoldedEdges(), 0) << report.template_quality.BriefReport();
  std::string why;
  EXPECT_TRUE(report.model_quality.Meets(SurfaceAims{}, &why)) << why;
  EXPECT_TRUE(ShapeDirectionsMeet(report.direction_quality, SurfaceAims{}, &why))
      << why << "\n"
      << DirectionSurfaceTable(report.direction_quality);
  // The template keeps MakeHuman's own sections, rounder than the aims.
  for (double turn : report.template_quality.section_turn_degrees) EXPECT_LT(turn, 60);
}

}  // namespace
}  // namespace d3p
