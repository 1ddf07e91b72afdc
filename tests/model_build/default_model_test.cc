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
}

}  // namespace
}  // namespace d3p
