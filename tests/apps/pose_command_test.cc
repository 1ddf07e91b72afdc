// d3p pose solve end to end on a simulated studio session (the body walking
// a CMU clip, silhouettes rendered, noisy 2D joints triangulated), against
// the simulation's true poses; and the bad inputs it must refuse by name,
// leaving nothing half-written.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "body/body_files.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

class PoseCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::optional<fs::path> data = test::DataDir();
    if (!data || !fs::exists(*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh") ||
        !fs::exists(*data / "makehuman/3dobjs/base.obj"))
      GTEST_SKIP() << "shared CMU clip or MakeHuman data absent";
    bvh_ = (*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh").string();
    session_ = dir_ / "studio";
    const test::CommandResult sim =
        test::RunD3p("studio simulate " + session_.string() + " --bvh " + bvh_ +
                     " --frames 6 --step 4 --masks --quiet");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    const test::CommandResult tri =
        test::RunD3p("triangulate --session " + session_.string() + " --quiet");
    ASSERT_EQ(tri.exit_code, 0) << tri.output;
  }
  test::ScratchDir dir_;
  fs::path session_;
  std::string bvh_;
};

TEST_F(PoseCommandTest, SolvesTheSessionAndItsPosesRender) {
  // The simulated subject is the mean body; its shape file plays the tape-measured one.
  const test::CommandResult r =
      test::RunD3p("pose solve --session " + session_.string() + " --shape " +
                   (session_ / "truth/shape.json").string() + " --truth " +
                   (session_ / "truth/poses.jsonl").string() + " --truth-shape " +
                   (session_ / "truth/shape.json").string() + " --overlay-every 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<PoseFrame> poses = ReadPosesJsonl(session_ / "groundtruth/poses.jsonl");
  EXPECT_EQ(poses.size(), 6u);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("mean vertex error ([0-9.]+) mm")))
      << r.output;
  EXPECT_LT(std::stod(m[1]), 20) << r.output;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("silhouette IoU mean ([0-9.]+)")))
      << r.output;
  EXPECT_GT(std::stod(m[1]), 0.95) << r.output;
  EXPECT_TRUE(fs::exists(session_ / "reports/poses/overlays/000000.png"));
  EXPECT_TRUE(fs::exists(session_ / "reports/poses/overlays/000003.png"));
  const test::CommandResult render =
      test::RunD3p("render --cameras " + (session_ / "calib/cameras.json").string() + " --poses " +
                   (session_ / "groundtruth/poses.jsonl").string() + " --out " +
                   (dir_ / "labels").string() + " --size 160x120 --quiet");
  EXPECT_EQ(render.exit_code, 0) << render.output;
}

// Without a shape file the bone scales come from the take's triangulated
// bones, then the shape from the silhouettes of five frames spread over the
// six: the simulated subject is the mean body, so every α lies near 0.
TEST_F(PoseCommandTest, WithoutAShapeTheShapeComesFromTheTake) {
  const test::CommandResult r =
      test::RunD3p("pose solve --session " + session_.string() + " --truth " +
                   (session_ / "truth/poses.jsonl").string() + " --truth-shape " +
                   (session_ / "truth/shape.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "bone scales from the median lengths")) << r.output;
  EXPECT_TRUE(test::Contains(r.output,
                             "fitted to the masks of 5 of 5 frames spread over the take "
                             "(000000, 000001, 000003, 000004, 000005)"))
      << r.output;
  BodyParameters estimate;
  ReadShapeFile(session_ / "groundtruth/shape_estimate.json", &estimate);
  EXPECT_LT(estimate.alpha.cwiseAbs().maxCoeff(), 0.04) << estimate.alpha.transpose();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("mean vertex error ([0-9.]+) mm")))
      << r.output;
  EXPECT_LT(std::stod(m[1]), 25) << r.output;
}

// A Pose2Sim-layout folder (Calib.toml, BODY_25 OpenPose folders, no masks),
// read as d3p triangulate reads it: solved from the 2D joints, the prior,
// the limits and the previous frame.
TEST_F(PoseCommandTest, APose2SimFolderWithoutMasksIsSolvedFromTheJoints) {
  const fs::path folder = dir_ / "pose2sim";
  const test::CommandResult sim =
      test::RunD3p("studio simulate " + folder.string() + " --layout pose2sim --bvh " + bvh_ +
                   " --frames 4 --step 4 --quiet");
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const test::CommandResult r = test::RunD3p(
      "pose solve --cameras " + (folder / "Calib.toml").string() + " --keypoints " +
      (folder / "pose").string() + " --layout 'cam*_json' -o " + (dir_ / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "(no masks given)")) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "4 of 4 frames solved")) << r.output;
  EXPECT_EQ(ReadPosesJsonl(dir_ / "out/poses.jsonl").size(), 4u);
}

TEST_F(PoseCommandTest, AMaskOfTheWrongSizeIsRefusedByName) {
  const fs::path mask = session_ / "masks/cam1/000002.png";
  ASSERT_TRUE(fs::exists(mask));
  cv::imwrite(mask.string(), cv::Mat(100, 80, CV_8U, cv::Scalar(255)));
  const test::CommandResult r = test::RunD3p("pose solve --session " + session_.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "000002.png")) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "80x100")) << r.output;
  EXPECT_FALSE(fs::exists(session_ / "groundtruth/poses.jsonl"));
}

TEST_F(PoseCommandTest, MasksOfACameraTheCalibrationLacksAreRefused) {
  fs::create_directories(session_ / "masks/cam7");
  const test::CommandResult r = test::RunD3p("pose solve --session " + session_.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "cam7")) << r.output;
  EXPECT_FALSE(fs::exists(session_ / "groundtruth/poses.jsonl"));
}

TEST_F(PoseCommandTest, NotANumberInTheKeypointsIsRefusedByFile) {
  const fs::path file = session_ / "keypoints2d/cam0/000001.json";
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t at = text.find("pose_keypoints_2d\":[");
  ASSERT_NE(at, std::string::npos) << text;
  text.insert(at + 20, "NaN,");
  std::ofstream(file) << text;
  const test::CommandResult r = test::RunD3p("pose solve --session " + session_.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "000001.json")) << r.output;
}

TEST_F(PoseCommandTest, APoseFileThatDoesNotFitTheModelIsRefusedByLine) {
  const fs::path truth = dir_ / "short.jsonl";
  std::ofstream(truth) << "{\"frame\": \"000000\", \"pose\": [0, 0, 0]}\n";
  const test::CommandResult r =
      test::RunD3p("pose solve --session " + session_.string() + " --truth " + truth.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(test::Contains(r.output, "short.jsonl:1")) << r.output;
  EXPECT_FALSE(fs::exists(session_ / "groundtruth/poses.jsonl"));
}

}  // namespace
}  // namespace d3p
