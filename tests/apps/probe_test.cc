// The hostile-user probes of the CLI: absurd numbers refused with the file,
// field, value and allowed range; messages that keep the cause; keypoint
// folders paired with cameras by name or refused. (Resume, the folder lock
// and kill -9: resume_test.cc.)

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <regex>

#include "body/skinning.h"
#include "core/camera_formats.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;
using test::Contains;
using test::RunD3p;

std::string Numbers(int count, const std::string& value) {
  std::string list = "[";
  for (int i = 0; i < count; ++i) list += (i ? ", " : "") + value;
  return list + "]";
}

std::string DemoCameras() {
  return (fs::path(D3P_SOURCE_DIR) / "data/demo/studio_cameras.json").string();
}

// The message of a failed run must hold every part.
void ExpectRefused(const test::CommandResult& r, int exit_code,
                   const std::vector<std::string>& parts) {
  EXPECT_EQ(r.exit_code, exit_code) << r.output;
  for (const std::string& part : parts)
    EXPECT_TRUE(Contains(r.output, part)) << part << "\n" << r.output;
  EXPECT_FALSE(Contains(r.output, "check failed")) << r.output;
  // A value shown as "nan" is one a check let through, unless the probe itself was NaN.
  const bool probe_is_nan =
      std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p == "nan"; });
  if (!probe_is_nan) {
    EXPECT_FALSE(Contains(r.output, "nan")) << r.output;
  }
}

class Probe : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(fs::path(D3P_BINARY).parent_path().parent_path() /
                    "share/d3p/default_body.d3pbody")) {
      GTEST_SKIP() << "no default body model (the shared MakeHuman / ANSUR II data are absent)";
    }
  }
  test::ScratchDir dir_;
};

TEST_F(Probe, AbsurdShapesAreRefusedNamingTheParameterAndTheBox) {
  WriteFileAtomic(dir_ / "huge.json", "{\"alpha\": [1e300, 0, 0, 0, 0, 0, 0, 0]}");
  ExpectRefused(RunD3p("shape measure huge.json", dir_.path()), 1,
                {"huge.json", "alpha[0]", "outside the model's box", "1e+300"});
  WriteFileAtomic(dir_ / "small.json", "{\"beta\": " + Numbers(kNumShapeOffsets, "-50") + "}");
  ExpectRefused(RunD3p("shape measure small.json", dir_.path()), 1,
                {"small.json", "beta[0]", "+-5 sigma", "--allow-extreme"});
  // Within ±10 σ with --allow-extreme; beyond, never.
  WriteFileAtomic(dir_ / "wide.json", "{\"alpha\": [0.3, 0, 0, 0, 0, 0, 0, 0]}");
  EXPECT_EQ(RunD3p("shape measure wide.json", dir_.path()).exit_code, 1);
  const auto extreme = RunD3p("shape measure wide.json --allow-extreme", dir_.path());
  EXPECT_EQ(extreme.exit_code, 0) << extreme.output;
  EXPECT_FALSE(Contains(extreme.output, "nan")) << extreme.output;
}

TEST_F(Probe, AbsurdCamerasPosesAndSizesAreRefused) {
  std::string cameras = ReadTextFile(DemoCameras());
  WriteFileAtomic(dir_ / "far.json", std::regex_replace(cameras, std::regex("1418\\.2"), "1e308"));
  ExpectRefused(RunD3p("cameras show far.json", dir_.path()), 1,
                {"far.json", "cameras[0]", "fx", "focal length", "1e+308"});
  // Camera names become folders: two of one name, or one that leaves the folder, are refused.
  WriteFileAtomic(dir_ / "twins.json",
                  std::regex_replace(cameras, std::regex("\"cam1\""), "\"cam0\""));
  WriteFileAtomic(dir_ / "one.jsonl", Numbers(45, "0") + "\n");
  ExpectRefused(RunD3p("render --cameras twins.json --poses one.jsonl --out o", dir_.path()), 1,
                {"twins.json", "cameras[1].name", "cam0"});
  WriteFileAtomic(dir_ / "escape.json",
                  std::regex_replace(cameras, std::regex("\"cam1\""), "\"../cam1\""));
  ExpectRefused(RunD3p("render --cameras escape.json --poses one.jsonl --out o", dir_.path()), 1,
                {"escape.json", "not usable as a folder name", "../cam1"});
  std::string far = "[1e300";
  for (int i = 1; i < 45; ++i) far += ", 0";
  WriteFileAtomic(dir_ / "far.jsonl", far + "]\n");
  ExpectRefused(
      RunD3p("render --cameras '" + DemoCameras() + "' --poses far.jsonl --out o", dir_.path()), 1,
      {"far.jsonl:1", "pose[0]", "+-100 m", "1e+300"});
  EXPECT_FALSE(fs::exists(dir_ / "o" / "d3p-units.jsonl"));  // refused before anything was made
  const std::string zero = Numbers(45, "0");
  WriteFileAtomic(dir_ / "twice.jsonl", "{\"frame\": \"a\", \"pose\": " + zero +
                                            "}\n{\"frame\": \"a\", \"pose\": " + zero + "}\n");
  ExpectRefused(
      RunD3p("render --cameras '" + DemoCameras() + "' --poses twice.jsonl --out o", dir_.path()),
      1, {"twice.jsonl:2", "frame", "already used on line 1"});
  WriteFileAtomic(dir_ / "short.jsonl", Numbers(44, "0") + "\n");
  ExpectRefused(
      RunD3p("render --cameras '" + DemoCameras() + "' --poses short.jsonl --out o", dir_.path()),
      1, {"short.jsonl:1", "expected an array of 45 numbers, found an array of 44"});
  for (const char* size : {"64x48.5", "64x48abc", "64x", "1e3x100"}) {
    ExpectRefused(RunD3p("render --cameras '" + DemoCameras() + "' --poses one.jsonl --out o " +
                             "--size " + size,
                         dir_.path()),
                  1, {"--size", size, "whole numbers"});
  }
  // Labels that cannot fit in memory are refused before rendering, with the numbers.
  ExpectRefused(RunD3p("render --cameras '" + DemoCameras() +
                           "' --poses one.jsonl --out big --size 8192x8192 --writers 4",
                       dir_.path()),
                1, {"--size", "MiB", "label sets", "--writers"});
  EXPECT_FALSE(fs::exists(dir_ / "big" / "cam0"));
  // NaN passes CLI11's range checks; d3p names the option.
  ExpectRefused(
      RunD3p("render --cameras '" + DemoCameras() + "' --poses one.jsonl --out o --sigma nan",
             dir_.path()),
      2, {"--sigma", "finite", "nan"});
  EXPECT_EQ(RunD3p("studio simulate s --frames 3 --sigma inf", dir_.path()).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

TEST_F(Probe, AbsurdMotionAndDetectionsAreRefused) {
  const std::string bvh =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\nFrames: 2\n"
      "Frame Time: 0.01\n0 0 0 0 0 0\n1e300 0 0 0 0 0\n";
  WriteFileAtomic(dir_ / "huge.bvh", bvh);
  ExpectRefused(RunD3p("body retarget huge.bvh -o p.jsonl", dir_.path()), 1,
                {"huge.bvh", "line 15", "1e300"});
  ASSERT_EQ(RunD3p("studio simulate s --frames 5 -q", dir_.path()).exit_code, 0);
  fs::path first;
  for (const auto& e : fs::recursive_directory_iterator(dir_ / "s" / "keypoints2d")) {
    if (e.path().extension() == ".json" && (first.empty() || e.path() < first)) first = e.path();
  }
  ASSERT_FALSE(first.empty());
  nlohmann::json openpose = nlohmann::json::parse(ReadTextFile(first));
  openpose["people"][0]["pose_keypoints_2d"][2] = 55;
  WriteFileAtomic(first, openpose.dump());
  ExpectRefused(
      RunD3p("triangulate --session s", dir_.path()), 1,
      {first.filename().string(), "pose_keypoints_2d[2]", "confidence must lie in [0, 2]", "55"});
}

TEST_F(Probe, MessagesKeepTheCause) {
  // A folder where the output file should go: the system's reason, not "Success".
  fs::create_directories(dir_ / "taken.obj" / "inside");
  ExpectRefused(RunD3p("body export -o taken.obj", dir_.path()), 1,
                {"taken.obj", "cannot replace: Is a directory"});
  // A number beyond double's range: the file is named.
  WriteFileAtomic(dir_ / "sheet.json",
                  "{\"units\": \"mm\", \"measurements\": {\"stature\": 1e999}}");
  ExpectRefused(RunD3p("shape fit sheet.json -o s.json", dir_.path()), 1, {"sheet.json"});
  // A one-camera calibration is bad input, not a bug.
  ASSERT_EQ(RunD3p("studio simulate s --frames 3 -q", dir_.path()).exit_code, 0);
  std::vector<Camera> cameras = ReadCameras(DemoCameras());
  cameras.resize(1);
  WriteCameras(dir_ / "one.json", cameras, CameraFileFormat::kD3pJson);
  ExpectRefused(
      RunD3p("triangulate --cameras one.json --keypoints s/keypoints2d -o out", dir_.path()), 1,
      {"one.json", "at least 2 cameras", "got 1"});
  // Config files: every error names the file; nothing crashes.
  WriteFileAtomic(dir_ / "nested.yaml", "sigma: [1, [2]]\n");
  WriteFileAtomic(dir_ / "typo.json", "{\"framez\": 2}");
  WriteFileAtomic(dir_ / "cut.json", "{\"frames\": ");
  for (const auto& [file, what] :
       std::vector<std::pair<std::string, std::string>>{{"nested.yaml", "line 1"},
                                                        {"typo.json", "unknown option \"framez\""},
                                                        {"cut.json", "invalid JSON/YAML"}}) {
    ExpectRefused(RunD3p("studio simulate s2 --config " + file, dir_.path()), 2, {file, what});
  }
  // A distorted lens too wide for the pinhole raster: the advice fits the options.
  nlohmann::json wide = nlohmann::json::parse(R"({"format": "d3p.cameras", "version": 1,
      "cameras": [{"name": "wide", "image_size": [8000, 16], "model": "opencv4",
      "focal": [1000, 1000], "principal_point": [3999.5, 7.5], "distortion": [-0.003, 0, 0, 0],
      "cam_from_world": {"rotation_wxyz": [1, 0, 0, 0], "translation": [0, 0, 3]}}]})");
  WriteFileAtomic(dir_ / "wide.json", wide.dump());
  WriteFileAtomic(dir_ / "one.jsonl", Numbers(45, "0") + "\n");
  const std::string render = "render --cameras wide.json --poses one.jsonl --labels mask --out w ";
  ExpectRefused(RunD3p(render + "--oversample 1", dir_.path()), 1,
                {"camera wide", "distortion", "lower --size, or check the distortion"});
  ExpectRefused(RunD3p(render + "--oversample 2", dir_.path()), 1, {"lower --oversample (now 2)"});
}

TEST_F(Probe, KeypointFoldersArePairedByNameOrSayHowTheyWere) {
  ASSERT_EQ(RunD3p("studio simulate s --frames 12 -q", dir_.path()).exit_code, 0);
  const fs::path keypoints = dir_ / "s" / "keypoints2d";
  const auto named = RunD3p("triangulate --session s", dir_.path());
  ASSERT_EQ(named.exit_code, 0) << named.output;
  EXPECT_TRUE(Contains(named.output, "cam0 <- cam0, cam1 <- cam1")) << named.output;
  // Names that pick nothing, in the right order: a warning with the pairing.
  fs::rename(keypoints / "cam0", keypoints / "a");
  fs::rename(keypoints / "cam1", keypoints / "b");
  const auto ordered = RunD3p("triangulate --session s", dir_.path());
  ASSERT_EQ(ordered.exit_code, 0) << ordered.output;
  EXPECT_TRUE(Contains(ordered.output, "taken in order: cam0 <- a, cam1 <- b")) << ordered.output;
  // The first two swapped (the issue's case): hardly any joint triangulates with them; refused,
  // naming the pairing.
  fs::rename(keypoints / "a", keypoints / "c");
  fs::rename(keypoints / "b", keypoints / "a");
  fs::rename(keypoints / "c", keypoints / "b");
  const auto swapped = RunD3p("triangulate --session s", dir_.path());
  ExpectRefused(swapped, 1,
                {"hardly any joint triangulates from three views with", "cam0 <- a, cam1 <- b",
                 "name each entry"});
}

}  // namespace
}  // namespace d3p
