// Drives the real d3p binary: exit codes, messages, config files, outputs.

#include <gtest/gtest.h>

#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "core/camera_formats.h"
#include "core/file_io.h"
#include "core/session.h"
#include "groundtruth/joints3d_io.h"
#include "tests/segmentation/green_composite.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;
using test::Contains;
using test::RunD3p;

TEST(Cli, HelpListsEveryCommand) {
  const auto r = RunD3p("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"version", "cameras convert", "cameras show", "session init",
                        "session validate", "triangulate", "studio simulate"}) {
    EXPECT_TRUE(Contains(r.output, c)) << c << "\n" << r.output;
  }
  const auto sub = RunD3p("cameras convert --help");
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_TRUE(Contains(sub.output, "--from")) << sub.output;
  EXPECT_TRUE(Contains(sub.output, "--config")) << sub.output;
  EXPECT_EQ(RunD3p("").exit_code, 2);
}

TEST(Cli, VersionPrintsTheVersion) {
  const auto r = RunD3p("version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(Contains(r.output, "d3p 0.")) << r.output;
  EXPECT_TRUE(Contains(r.output, "OpenCV")) << r.output;
}

TEST(Cli, BadUsageExitsTwoWithAHint) {
  const auto unknown = RunD3p("calibrate-everything");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(Contains(unknown.output, "unknown command 'calibrate-everything'")) << unknown.output;
  EXPECT_TRUE(Contains(unknown.output, "d3p --help")) << unknown.output;
  const auto option = RunD3p("cameras convert a.json b.json --bogus");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_TRUE(Contains(option.output, "--bogus")) << option.output;
  EXPECT_TRUE(Contains(option.output, "d3p cameras convert --help")) << option.output;
  const auto value = RunD3p("cameras convert a.json b.json --to klingon");
  EXPECT_EQ(value.exit_code, 2);
  EXPECT_TRUE(Contains(value.output, "klingon")) << value.output;
  EXPECT_EQ(RunD3p("cameras convert a.json").exit_code, 2);  // missing OUTPUT
  EXPECT_EQ(RunD3p("cameras").exit_code, 2);                 // group without command
  EXPECT_EQ(RunD3p("session init x --cameras 0").exit_code, 2);
}

TEST(Cli, FailedRunExitsOneNamingFileFieldAndValue) {
  test::ScratchDir dir;
  std::mt19937 rng(1);
  std::vector<Camera> cams = test::RandomRig(rng, 1);
  cams[0].fx = 1234.5;
  WriteCameras(dir / "good.toml", cams);
  std::string text = ReadTextFile(dir / "good.toml");
  text.replace(text.find("[ 1234.5"), 8, "[ -1234.5");
  WriteFileAtomic(dir / "bad.toml", text);
  const auto r = RunD3p("cameras convert bad.toml out.json", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.output, "bad.toml")) << r.output;
  EXPECT_TRUE(Contains(r.output, "cam_01.matrix")) << r.output;
  EXPECT_TRUE(Contains(r.output, "-1234.5")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.json"));
  const auto missing = RunD3p("cameras show nowhere.json", dir.path());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_TRUE(Contains(missing.output, "nowhere.json")) << missing.output;
}

TEST(Cli, ConvertShowAndEffectiveConfig) {
  test::ScratchDir dir;
  std::mt19937 rng(2);
  const auto rig = test::RandomRig(rng, 4);
  WriteCameras(dir / "rig.json", rig);
  auto r = RunD3p("cameras convert rig.json rig.toml", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "converted 4 cameras")) << r.output;
  EXPECT_FALSE(Contains(r.output, "[debug]")) << r.output;
  const auto verbose = RunD3p("cameras convert rig.json rig2.toml --verbose", dir.path());
  EXPECT_TRUE(Contains(verbose.output, "[debug] read 4 cameras from rig.json (d3p)"))
      << verbose.output;
  EXPECT_EQ(ReadCameras(dir / "rig.toml").size(), 4u);
  const auto config = nlohmann::json::parse(ReadTextFile(dir / "rig.toml.config.json"));
  EXPECT_EQ(config["input"], "rig.json");
  EXPECT_EQ(config["output"], "rig.toml");
  EXPECT_EQ(config["d3p_command"], "cameras convert");
  r = RunD3p("cameras convert rig.toml colmap_model --to colmap", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "colmap_model" / "images.txt"));
  EXPECT_TRUE(fs::exists(dir / "colmap_model" / "d3p-config.json"));
  r = RunD3p("cameras show colmap_model", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "4 cameras")) << r.output;
  EXPECT_TRUE(Contains(r.output, "cam3")) << r.output;
  EXPECT_TRUE(Contains(r.output, "1920 x 1200")) << r.output;
  // The effective configuration reproduces the run.
  fs::remove(dir / "rig.toml");
  r = RunD3p("cameras convert --config rig.toml.config.json", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadCameras(dir / "rig.toml").size(), 4u);
}

TEST(Cli, OptionsFromJsonAndYamlConfigFiles) {
  test::ScratchDir dir;
  std::mt19937 rng(3);
  WriteCameras(dir / "rig.json", test::RandomRig(rng, 2));
  WriteFileAtomic(dir / "c.yaml", "input: rig.json\noutput: out.data\nto: opencv-xml\n");
  auto r = RunD3p("cameras convert --config c.yaml", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadCameras(dir / "out.data", CameraFileFormat::kOpenCvXml).size(), 2u);
  WriteFileAtomic(dir / "c.json", "{\"input\": \"rig.json\", \"output\": \"out2.yml\"}");
  r = RunD3p("cameras convert --config c.json", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadCameras(dir / "out2.yml").size(), 2u);
  // Command line wins over the file.
  r = RunD3p("cameras convert --config c.json rig.json out3.toml", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out3.toml"));
  WriteFileAtomic(dir / "bad.yaml", "input: [unclosed\n");
  r = RunD3p("cameras convert --config bad.yaml", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.output, "line")) << r.output;
  WriteFileAtomic(dir / "typo.json", "{\"inptu\": \"rig.json\"}");
  r = RunD3p("cameras convert --config typo.json", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(Contains(r.output, "inptu")) << r.output;
}

TEST(Cli, SessionInitInfoValidate) {
  test::ScratchDir dir;
  auto r = RunD3p("session init actor7 --cameras 4 --fps 60", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(Contains(r.output, "[debug]")) << r.output;
  EXPECT_TRUE(Contains(RunD3p("session init verbose7 --verbose", dir.path()).output,
                       "[debug] created session"));
  EXPECT_TRUE(Contains(r.output, "4 cameras at 60 fps")) << r.output;
  r = RunD3p("session info actor7", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "cam3")) << r.output;
  EXPECT_TRUE(Contains(r.output, "d3p session init actor7 --cameras 4 --fps 60")) << r.output;
  const Session s = Session::Open(dir / "actor7");
  ASSERT_EQ(s.history().size(), 1u);
  EXPECT_EQ(s.history()[0].config["fps"], 60);
  r = RunD3p("session validate actor7", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "session is valid")) << r.output;
  WriteFileAtomic(dir / "actor7" / "keypoints2d" / "cam2" / "000001.json", "{\"people\": 3}");
  r = RunD3p("session validate actor7", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Contains(r.output, "000001.json")) << r.output;
  EXPECT_TRUE(Contains(r.output, "validate keypoints: 1/1"))
      << r.output;  // plain progress lines off a terminal
  r = RunD3p("session init actor7", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.output, "already exists")) << r.output;
}

TEST(Cli, BodySkeletonTableMatchesTheDocs) {
  const auto r = RunD3p("body skeleton --markdown");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "left_elbow_flexion")) << r.output;
  // docs/body_model.md carries this table verbatim: regenerate it when the skeleton changes.
  const std::string docs = ReadTextFile(fs::path(D3P_SOURCE_DIR) / "docs" / "body_model.md");
  EXPECT_TRUE(Contains(docs, r.output))
      << "docs/body_model.md is out of date; paste 'd3p body skeleton --markdown'";
  const auto text = RunD3p("body skeleton");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_TRUE(Contains(text.output, "45 DOF")) << text.output;
}

TEST(Cli, BodyPreviewRendersMocapToPng) {
  const auto data = test::DataDir();
  if (!data || !fs::exists(*data / "makehuman/3dobjs/base.obj") ||
      !fs::exists(*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh")) {
    GTEST_SKIP() << "shared MakeHuman assets or CMU clips absent";
  }
  test::ScratchDir dir;
  const auto r =
      RunD3p("body preview --bvh '" + (*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh").string() +
                 "' --frames 4 --views 0 90 -o walk.png",
             dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "wrote 8 tiles")) << r.output;
  const cv::Mat image = cv::imread((dir / "walk.png").string());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 4 * 260);  // four poses across, two views down
  EXPECT_EQ(image.rows, 2 * 400);
  EXPECT_TRUE(fs::exists(dir / "walk.png.config.json"));
  const auto unknown = RunD3p("body preview --sigma-grid no_such_shape -o x.png", dir.path());
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_TRUE(Contains(unknown.output, "no_such_shape")) << unknown.output;
}

TEST(Cli, BodyBuildDefaultInfoExport) {
  const auto data = test::DataDir();
  if (!data || !fs::exists(*data / "makehuman/3dobjs/base.obj") || !fs::exists(*data / "ansur2")) {
    GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
  }
  test::ScratchDir dir;
  const auto built =
      RunD3p("body build-default --data '" + data->string() + "' -o model.d3pbody", dir.path());
  ASSERT_EQ(built.exit_code, 0) << built.output;
  EXPECT_TRUE(Contains(built.output, "stature")) << built.output;
  const auto info = RunD3p("body info --model model.d3pbody", dir.path());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_TRUE(Contains(info.output, "closed, 2-manifold, genus 0")) << info.output;
  EXPECT_TRUE(Contains(info.output, "head left")) << info.output;
  EXPECT_TRUE(Contains(info.output, "shoulder_slope")) << info.output;
  WriteFileAtomic(dir / "shape.json", R"({"alpha": [0.05, 0, 0, 0, 0, 0, 0, 0]})");
  std::string pose = "{\"pose\": [0";
  for (int i = 1; i < 45; ++i) pose += i == 20 ? ", 1.2" : ", 0";
  WriteFileAtomic(dir / "pose.json", pose + "]}");
  for (const char* ext : {"obj", "ply", "glb"}) {
    const auto r = RunD3p(
        std::string(
            "body export --model model.d3pbody --shape shape.json --pose pose.json -o body.") +
            ext,
        dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_GT(fs::file_size(dir / (std::string("body.") + ext)), 100000u) << ext;
  }
  const auto bad = RunD3p("body export --model model.d3pbody -o body.stl", dir.path());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(Contains(bad.output, ".stl")) << bad.output;
  WriteFileAtomic(dir / "short.json", R"({"pose": [1, 2, 3]})");
  const auto short_pose =
      RunD3p("body export --model model.d3pbody --pose short.json -o x.obj", dir.path());
  EXPECT_EQ(short_pose.exit_code, 1);
  EXPECT_TRUE(Contains(short_pose.output, "short.json") && Contains(short_pose.output, "45"))
      << short_pose.output;
}

TEST(Cli, RenderWritesEveryLabelAndResumes) {
  const auto data = test::DataDir();
  if (!data || !fs::exists(*data / "makehuman/3dobjs/base.obj") ||
      !fs::exists(*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh")) {
    GTEST_SKIP() << "shared MakeHuman / CMU data absent";
  }
  test::ScratchDir dir;
  const std::string cameras = (fs::path(D3P_SOURCE_DIR) / "data/demo/studio_cameras.json").string();
  const auto poses =
      RunD3p("body retarget '" + (*data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh").string() +
                 "' --step 40 --max-frames 2 -o poses.jsonl",
             dir.path());
  ASSERT_EQ(poses.exit_code, 0) << poses.output;
  const auto r = RunD3p(
      "render --cameras '" + cameras + "' --poses poses.jsonl --out out --size 160x120 --preview",
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "rendered 8 label sets")) << r.output;
  const fs::path cam0 = dir / "out" / "cam0";
  for (const char* suffix :
       {"_iuv.png", "_mask.png", "_pof.npy", "_poflimbs.png", "_heatmaps.npy", "_depth.npy",
        "_rgb.png", "_faceid.npy", "_bary.npy", "_labels.json"}) {
    EXPECT_TRUE(fs::exists(cam0 / (std::string("000001") + suffix))) << suffix;
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "preview_cam0.png"));
  const auto record = nlohmann::json::parse(ReadTextFile(cam0 / "000001_labels.json"));
  EXPECT_EQ(record["camera"], "cam0");
  EXPECT_EQ(record["keypoints"].size(), 18u);
  EXPECT_EQ(record["pose"].size(), 45u);
  EXPECT_EQ(record["image_size"][0], 160);
  // IUV PNG, rgb order: red = chart, on exactly the mask's pixels.
  const cv::Mat iuv = cv::imread((cam0 / "000001_iuv.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat mask = cv::imread((cam0 / "000001_mask.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(iuv.size(), cv::Size(160, 120));
  std::vector<cv::Mat> bgr;
  cv::split(iuv, bgr);
  double lo, hi;
  cv::minMaxLoc(bgr[2], &lo, &hi);
  EXPECT_LE(hi, 24);
  EXPECT_EQ(cv::countNonZero((bgr[2] > 0) != (mask > 0)), 0);
  EXPECT_GT(cv::countNonZero(mask), 200);
  // A rerun skips finished frames; removing one frame's record redoes just it.
  fs::remove(dir / "out" / "cam2" / "000041_labels.json");
  const auto again =
      RunD3p("render --cameras '" + cameras + "' --poses poses.jsonl --out out --size 160x120",
             dir.path());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(Contains(again.output, "rendered 1 label sets")) << again.output;
  EXPECT_TRUE(Contains(again.output, "7 already complete")) << again.output;
  WriteFileAtomic(dir / "bad.jsonl", "[1, 2]\n");
  const auto bad =
      RunD3p("render --cameras '" + cameras + "' --poses bad.jsonl --out out2", dir.path());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(Contains(bad.output, "bad.jsonl:1")) << bad.output;
  const auto kinds = RunD3p(
      "render --cameras '" + cameras + "' --poses poses.jsonl --out out3 --labels iuv,normals",
      dir.path());
  EXPECT_EQ(kinds.exit_code, 1);
  EXPECT_TRUE(Contains(kinds.output, "normals")) << kinds.output;
}

TEST(Cli, ShapeFitFromAnAnsurRowAndASheet) {
  const auto data = test::DataDir();
  const auto csv = data ? *data / "ansur2/ANSUR_II_FEMALE_Public.shared.csv" : fs::path();
  if (!data || !fs::exists(csv) || !fs::exists(*data / "makehuman"))
    GTEST_SKIP() << "shared ANSUR II / MakeHuman data absent";
  test::ScratchDir dir;
  const std::string text = ReadTextFile(csv);
  const size_t line2 = text.find('\n') + 1;
  const std::string id = text.substr(line2, text.find(',', line2) - line2);
  const auto r = RunD3p(
      "shape fit --ansur '" + csv.string() + "' --subject " + id + " -o fit/shape.json --seed 4",
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "waistcircumference")) << r.output;
  EXPECT_TRUE(Contains(r.output, "mean |residual|")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "fit" / "shape.png"));
  const auto shape = nlohmann::json::parse(ReadTextFile(dir / "fit" / "shape.json"));
  EXPECT_EQ(shape["alpha"].size(), 8u);
  EXPECT_EQ(shape["report"]["seed"], 4);
  EXPECT_EQ(shape["report"]["measurements"].size(), 44u);
  // The fitted shape measures what the report says.
  const auto m = RunD3p("shape measure fit/shape.json", dir.path());
  ASSERT_EQ(m.exit_code, 0) << m.output;
  std::ostringstream stature;
  stature << std::fixed << std::setprecision(1)
          << shape["report"]["measurements"][0]["fitted_mm"].get<double>();
  EXPECT_TRUE(Contains(m.output, stature.str())) << m.output << " vs " << stature.str();
  // A sheet with a subset, in centimetres; an unknown name is an error listing the valid ones.
  WriteFileAtomic(
      dir / "sheet.json",
      R"({"units": "cm", "measurements": {"stature": 168, "chestcircumference": 92, "waistcircumference": 78}})");
  const auto sheet = RunD3p("shape fit sheet.json -o s.json --no-pictures", dir.path());
  ASSERT_EQ(sheet.exit_code, 0) << sheet.output;
  EXPECT_TRUE(Contains(sheet.output, "41 of 44 measurements not given")) << sheet.output;
  WriteFileAtomic(dir / "bad.json", R"({"units": "cm", "measurements": {"inseam": 80}})");
  const auto bad = RunD3p("shape fit bad.json -o b.json", dir.path());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(Contains(bad.output, "inseam") && Contains(bad.output, "stature, acromialheight"))
      << bad.output;
  EXPECT_FALSE(fs::exists(dir / "b.json"));
}

// A simulated studio session, triangulated in place and scored against its truth.
TEST(Cli, TriangulateASimulatedSession) {
  test::ScratchDir dir;
  auto r = RunD3p("studio simulate studio --frames 60 --spurious 0.2", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "studio" / "keypoints2d" / "cam3" / "000059.json"));
  r = RunD3p("triangulate --session studio --truth studio/truth/joints3d.jsonl", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "left_ankle")) << r.output;
  const size_t at = r.output.find("mean 3D error ");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_LT(std::stod(r.output.substr(at + 14)), 10.0) << r.output;
  for (const char* file : {"groundtruth/joints3d.jsonl", "groundtruth/joints3d.trc",
                           "groundtruth/joints3d.csv", "reports/triangulation.png"}) {
    EXPECT_TRUE(fs::exists(dir / "studio" / file)) << file;
  }
  EXPECT_FALSE(cv::imread((dir / "studio" / "reports" / "triangulation.png").string()).empty());
  const Session session = Session::Open(dir / "studio");
  ASSERT_EQ(session.history().size(), 2u);
  EXPECT_EQ(session.history()[1].command, "triangulate");
}

// Pose2Sim's layout: a Calib.toml and per-camera folders of BODY_25 OpenPose JSON.
TEST(Cli, TriangulatePose2SimStyleFolders) {
  test::ScratchDir dir;
  auto r = RunD3p("studio simulate p2s --layout pose2sim --frames 40 --second-person", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(
      fs::exists(dir / "p2s" / "pose" / "cam02_json" / "cam02_000000000039_keypoints.json"));
  r = RunD3p(
      "triangulate --cameras p2s/Calib.toml --keypoints p2s/pose --layout 'cam*_json' -o out "
      "--truth p2s/truth/joints3d.jsonl",
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "4 cameras, 40 frames")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "joints3d.trc"));
  EXPECT_TRUE(fs::exists(dir / "out" / "joints3d.jsonl.config.json"));
  // Both people (the second half a lap behind), each in its own files.
  r = RunD3p(
      "triangulate --cameras p2s/Calib.toml --keypoints p2s/pose --layout 'cam*_json' -o all "
      "--person all",
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "2 people")) << r.output;
  for (const char* file : {"joints3d_P1.jsonl", "joints3d_P1.trc", "joints3d_P2.csv",
                           "triangulation_P2.png", "joints3d.jsonl.config.json"}) {
    EXPECT_TRUE(fs::exists(dir / "all" / file)) << file;
  }
  EXPECT_FALSE(fs::exists(dir / "all" / "joints3d_P3.jsonl"));
  std::vector<std::string> names;
  for (const Camera& c : ReadCameras(dir / "p2s" / "Calib.toml")) names.push_back(c.name);
  const std::vector<FrameJoints> first =
                                     ReadJoints3dJsonl(dir / "all" / "joints3d_P1.jsonl", names),
                                 second =
                                     ReadJoints3dJsonl(dir / "all" / "joints3d_P2.jsonl", names);
  ASSERT_EQ(first.size(), 40u);
  ASSERT_EQ(second.size(), 40u);
  // Half a lap apart: the two people's necks are metres apart in every frame.
  for (size_t f = 0; f < first.size(); ++f) {
    if (first[f].joints[1].valid() && second[f].joints[1].valid()) {
      EXPECT_GT((first[f].joints[1].point - second[f].joints[1].point).norm(), 1.0) << f;
    }
  }
  EXPECT_EQ(RunD3p("triangulate --cameras p2s/Calib.toml --keypoints p2s/pose --layout 'cam*_json' "
                   "-o all2 --person all --near 1,1",
                   dir.path())
                .exit_code,
            2);
  // Usage and input errors.
  EXPECT_EQ(RunD3p("triangulate", dir.path()).exit_code, 2);
  EXPECT_EQ(
      RunD3p("triangulate --cameras p2s/Calib.toml --keypoints p2s/pose", dir.path()).exit_code, 2);
  r = RunD3p("triangulate --cameras p2s/Calib.toml --keypoints p2s/pose --layout 'nope*' -o out2",
             dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.output, "--layout") && Contains(r.output, "nope*")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out2" / "joints3d.jsonl"));
}

// Green-screen images in a session (two cameras, five frames of a figure
// moving across, textured with a real photograph): masks against the truth,
// the report and the sheet; then a corrupted image.
TEST(Cli, SegmentASessionOfGreenScreenImages) {
  const cv::Mat photo = cv::imread((test::kOpencvData / "basketball1.png").string());
  if (photo.empty()) GTEST_SKIP() << "needs Debian's opencv-doc (basketball1.png)";
  test::ScratchDir dir;
  ASSERT_EQ(RunD3p("session init s --cameras 2", dir.path()).exit_code, 0);
  std::map<std::pair<int, int>, cv::Mat> truth;
  for (int c = 0; c < 2; ++c) {
    fs::create_directories(dir / "s" / "images" / ("cam" + std::to_string(c)));
    for (int f = 0; f < 5; ++f) {
      const test::Composite composite =
          test::Compose(photo, test::DrawFigure(4 * f - 40 * c), 0, 10 * c + f);
      cv::imwrite(
          (dir / "s" / "images" / ("cam" + std::to_string(c)) / (FrameStem(f) + ".png")).string(),
          composite.image);
      truth[{c, f}] = composite.alpha >= 0.5f;
    }
  }
  auto r = RunD3p("segment --session s --alpha", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Contains(r.output, "cam1: 5 frames, 0 flagged")) << r.output;
  for (const auto& [key, mask] : truth) {
    const fs::path path = dir / "s" / "masks" / ("cam" + std::to_string(key.first)) /
                          (FrameStem(key.second) + ".png");
    const cv::Mat got = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(got.empty()) << path;
    const double iou = double(cv::countNonZero(got & mask)) / cv::countNonZero(got | mask);
    EXPECT_GE(iou, 0.97) << path;
    EXPECT_TRUE(fs::exists(dir / "s" / "alphas" / ("cam" + std::to_string(key.first)) /
                           (FrameStem(key.second) + ".png")));
  }
  const nlohmann::json report =
      nlohmann::json::parse(ReadTextFile(dir / "s" / "reports" / "segmentation.json"));
  ASSERT_EQ(report["cameras"].size(), 2u);
  EXPECT_EQ(report["cameras"][1]["frames"].size(), 5u);
  EXPECT_GT(report["cameras"][0]["frames"][2]["area"].get<int>(), 30000);
  EXPECT_FALSE(cv::imread((dir / "s" / "reports" / "segmentation_sheet.png").string()).empty());
  EXPECT_EQ(Session::Open(dir / "s").history().back().command, "segment");
  // A corrupted image: an error naming it; the masks written before stay.
  WriteFileAtomic(dir / "s" / "images" / "cam1" / "000005.png", "not a png");
  r = RunD3p("segment --session s", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.output, "000005.png") && Contains(r.output, "cannot be read")) << r.output;
  EXPECT_TRUE(fs::exists(dir / "s" / "masks" / "cam0" / "000004.png"));
  // A camera without images.
  fs::remove_all(dir / "s" / "images" / "cam1");
  r = RunD3p("segment --session s", dir.path());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(Contains(r.output, "images") && Contains(r.output, "cam1")) << r.output;
}

}  // namespace
}  // namespace d3p
