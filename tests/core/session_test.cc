#include "core/session.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/keypoints.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

TEST(Session, CreateOpenAndRecordHistory) {
  test::ScratchDir dir;
  SessionOptions options;
  options.num_cameras = 3;
  options.frame_rate = 60;
  Session s = Session::Create(dir / "actor1", options);
  EXPECT_EQ(s.id(), "actor1");
  EXPECT_EQ(s.cameras(), (std::vector<std::string>{"cam0", "cam1", "cam2"}));
  EXPECT_TRUE(fs::is_directory(dir / "actor1" / "raw" / "cam2"));
  s.RecordCommand({"cameras convert", {"a.yml", "b.json"}, {{"input", "a.yml"}}, "", ""});
  const Session reopened = Session::Open(dir / "actor1");
  EXPECT_EQ(reopened.frame_rate(), 60);
  ASSERT_EQ(reopened.history().size(), 1u);
  EXPECT_EQ(reopened.history()[0].command, "cameras convert");
  EXPECT_EQ(reopened.history()[0].arguments[1], "b.json");
  EXPECT_EQ(reopened.history()[0].config["input"], "a.yml");
  EXPECT_FALSE(reopened.history()[0].time.empty());
  EXPECT_EQ(reopened.KeypointsPath("cam1", 12),
            dir / "actor1" / "keypoints2d" / "cam1" / "000012.json");
  EXPECT_EQ(reopened.CamerasPath(), dir / "actor1" / "calib" / "cameras.json");
  // Two commands that opened the session before either recorded: both records stay.
  Session first = Session::Open(dir / "actor1"), second = Session::Open(dir / "actor1");
  first.RecordCommand({"triangulate", {}, {}, "", ""});
  second.RecordCommand({"render", {}, {}, "", ""});
  const Session both = Session::Open(dir / "actor1");
  ASSERT_EQ(both.history().size(), 3u);
  EXPECT_EQ(both.history()[1].command, "triangulate");
  EXPECT_EQ(both.history()[2].command, "render");
  // No temporary files left behind by the atomic writes.
  for (const auto& e : fs::directory_iterator(dir / "actor1")) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos);
  }
}

TEST(Session, RefusesToOverwriteAndRejectsBadOptions) {
  test::ScratchDir dir;
  Session::Create(dir / "s", {});
  EXPECT_THROW(Session::Create(dir / "s", {}), Error);
  SessionOptions bad;
  bad.cameras = {"a", "a"};
  EXPECT_THROW(Session::Create(dir / "t", bad), Error);
  bad.cameras = {"a/b"};
  EXPECT_THROW(Session::Create(dir / "t", bad), Error);
  bad = {};
  bad.frame_rate = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("frame_rate"), std::string::npos);
  EXPECT_THROW(Session::Open(dir / "nothing"), Error);
}

TEST(Session, ValidateFindsProblems) {
  test::ScratchDir dir;
  Session s = Session::Create(dir / "s", {});
  std::mt19937 rng(3);
  WriteCameras(s.CamerasPath(), test::RandomRig(rng, 4));
  OpenPoseFrame frame;
  frame.people = {FromD3pKeypoints({}, KeypointLayout::kCoco18)};
  for (int f = 0; f < 5; ++f)
    WriteFileAtomic(s.KeypointsPath("cam0", f), SerializeOpenPoseJson(frame));
  std::vector<ProgressEvent> events;
  SessionValidationSummary v = s.Validate([&](const ProgressEvent& e) { events.push_back(e); });
  EXPECT_TRUE(v.ok()) << v.BriefReport();
  EXPECT_EQ(v.files_checked, 6);
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().finished);
  EXPECT_EQ(events.back().done, 5);
  EXPECT_EQ(events.back().total, 5);
  // What d3p render writes beside the per-camera label folders is part of the layout.
  for (const char* file : {".d3p-lock", "d3p-units.jsonl", "d3p-config.json", "preview_cam0.png"})
    WriteFileAtomic(dir / "s" / "labels" / file, "x");
  fs::create_directories(dir / "s" / "labels" / "cam0");
  EXPECT_TRUE(s.Validate().ok()) << s.Validate().BriefReport();

  // A broken keypoint file, a folder for an unknown camera, mismatching calibration.
  WriteFileAtomic(s.KeypointsPath("cam1", 3), "{\"people\": [");
  fs::create_directories(dir / "s" / "masks" / "cam9");
  WriteCameras(s.CamerasPath(), test::RandomRig(rng, 3));
  std::ofstream(dir / "s" / ".session.json.tmp.1.2") << "x";
  v = s.Validate();
  EXPECT_FALSE(v.ok());
  const std::string report = v.BriefReport();
  EXPECT_NE(report.find("000003.json"), std::string::npos) << report;
  EXPECT_NE(report.find("cam9"), std::string::npos) << report;
  EXPECT_NE(report.find("differ from the manifest"), std::string::npos) << report;
  EXPECT_NE(report.find("leftover temporary file"), std::string::npos) << report;
  EXPECT_EQ(v.errors.size(), 3u) << report;
}

}  // namespace
}  // namespace d3p
