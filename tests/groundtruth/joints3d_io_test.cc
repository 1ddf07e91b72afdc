#include "groundtruth/joints3d_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "simulation/studio.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

using test::ErrorOf;

namespace fs = std::filesystem;

std::vector<std::string> Names(const std::vector<Camera>& cameras) {
  std::vector<std::string> names;
  for (const Camera& c : cameras) names.push_back(c.name);
  return names;
}

std::vector<FrameJoints> SomeJoints(const std::vector<Camera>& cameras) {
  simulation::DetectionNoiseOptions noise;
  noise.swap_view = 1;
  noise.swap_rate = 0.5;
  return TriangulateSequence(cameras, simulation::SimulateDetections(cameras, {simulation::WalkingFigure(40, 50)}, noise), {});
}

TEST(Joints3dIo, JsonlRoundTripsEveryField) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameJoints> frames = SomeJoints(cameras);
  const std::string text = SerializeJoints3dJsonl(frames, Names(cameras));
  const std::vector<FrameJoints> back = ParseJoints3dJsonl(text, "joints3d.jsonl", Names(cameras));
  ASSERT_EQ(back.size(), frames.size());
  int swaps = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    EXPECT_EQ(back[f].frame, frames[f].frame);
    EXPECT_EQ(back[f].person, frames[f].person);
    EXPECT_EQ(back[f].swapped, frames[f].swapped);
    for (unsigned char s : frames[f].swapped) swaps += s != 0;
    for (int k = 0; k < kNumKeypoints; ++k) {
      const JointEstimate &a = frames[f].joints[k], &b = back[f].joints[k];
      EXPECT_EQ(a.status, b.status);
      EXPECT_EQ(a.views_used, b.views_used);
      if (!a.valid()) continue;
      EXPECT_EQ(a.point, b.point);  // shortest round-trip numbers
      EXPECT_EQ(a.covariance, b.covariance);
      for (size_t v = 0; v < cameras.size(); ++v) {
        EXPECT_TRUE(a.reprojection_error_px[v] == b.reprojection_error_px[v] ||
                    (std::isnan(a.reprojection_error_px[v]) && std::isnan(b.reprojection_error_px[v])));
      }
    }
  }
  EXPECT_GT(swaps, 5);
  EXPECT_EQ(SerializeJoints3dJsonl(back, Names(cameras)), text);
}

TEST(Joints3dIo, BadLinesNameTheLineFieldAndValue) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::string good = SerializeJoints3dJsonl(SomeJoints(cameras), Names(cameras));
  const std::string first = good.substr(0, good.find('\n') + 1);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = first;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    return ErrorOf([&] { ParseJoints3dJsonl(s, "j.jsonl", Names(cameras)); });
  };
  std::string e = with("\"status\":\"", "\"status\":\"great");
  EXPECT_NE(e.find("j.jsonl:1"), std::string::npos) << e;
  EXPECT_NE(e.find("joints[0].status"), std::string::npos) << e;
  EXPECT_NE(e.find("great"), std::string::npos) << e;
  e = with("\"cam0\"", "\"cam9\"");
  EXPECT_NE(e.find("cam9"), std::string::npos) << e;
  e = with("\"name\":\"nose\"", "\"name\":\"tail\"");
  EXPECT_NE(e.find("tail"), std::string::npos) << e;
  e = ErrorOf([&] { ParseJoints3dJsonl(first + first, "j.jsonl", Names(cameras)); });
  EXPECT_NE(e.find("j.jsonl:2"), std::string::npos) << e;
  EXPECT_NE(e.find("frame"), std::string::npos) << e;
}

TEST(Joints3dIo, TrcAndCsvHoldEveryFrameInMetres) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameJoints> frames = SomeJoints(cameras);
  const std::string trc = SerializeTrc(frames, 50, "walk.trc");
  std::vector<std::string> lines;
  for (size_t b = 0, e; b < trc.size(); b = e + 1) {
    e = trc.find('\n', b);
    lines.push_back(trc.substr(b, e - b));
  }
  ASSERT_EQ(lines.size(), 6 + frames.size());
  EXPECT_EQ(lines[0], "PathFileType\t4\t(X/Y/Z)\twalk.trc");
  EXPECT_EQ(lines[2], "50\t50\t40\t18\tm\t50\t0\t40");
  EXPECT_EQ(lines[5], "");
  // Frame 10's nose in Y-up order: (y, z, x) of the world point.
  std::istringstream row(lines[6 + 10]);
  double frame, time, x, y, z;
  row >> frame >> time >> x >> y >> z;
  const Eigen::Vector3d nose = frames[10].joints[0].point;
  EXPECT_EQ(frame, 10);
  EXPECT_DOUBLE_EQ(time, 0.2);
  EXPECT_NEAR(x, nose.y(), 1e-8);
  EXPECT_NEAR(y, nose.z(), 1e-8);
  EXPECT_NEAR(z, nose.x(), 1e-8);
  const std::string csv = SerializeJointsCsv(frames, 50);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(frames.size() + 1));
  EXPECT_EQ(csv.substr(0, 45), "frame,time_s,nose_x,nose_y,nose_z,nose_status");
}

// OpenPose folders (BODY_25, in camera order or by name) and COCO files read
// back the detections that were written, in d3p's 18.
TEST(Joints3dIo, KeypointFoldersReadBackWhatWasWritten) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameDetections> detections = simulation::SimulateDetections(cameras, {simulation::WalkingFigure(6, 50)}, {});
  test::ScratchDir dir;
  for (size_t v = 0; v < cameras.size(); ++v) {
    const fs::path folder = dir / ("view" + std::to_string(v + 1) + "_json");
    fs::create_directories(folder);
    std::vector<CocoImageKeypoints> coco;
    for (const FrameDetections& f : detections) {
      if (f.frame == 3 && v == 2) continue;  // a frame this camera lacks
      OpenPoseFrame frame;
      frame.layout = KeypointLayout::kBody25;
      for (const Keypoints18& k : f.views[v]) frame.people.push_back(FromD3pKeypoints(k, KeypointLayout::kBody25));
      WriteFileAtomic(folder / ("run_" + std::to_string(1000 + f.frame).substr(1) + "_keypoints.json"), SerializeOpenPoseJson(frame));
      CocoImageKeypoints image;
      image.image_id = f.frame;
      for (const Keypoints18& k : f.views[v]) image.people.push_back(FromD3pKeypoints(k, KeypointLayout::kCoco17));
      coco.push_back(image);
    }
    fs::create_directories(dir / "coco");
    WriteFileAtomic(dir / "coco" / (cameras[v].name + ".json"), SerializeCocoKeypointsJson(coco));
    // COCO per frame, in a folder per camera.
    for (const CocoImageKeypoints& image : coco) {
      fs::create_directories(dir / "coco_frames" / cameras[v].name);
      WriteFileAtomic(dir / "coco_frames" / cameras[v].name / ("frame" + std::to_string(image.image_id) + ".json"), SerializeCocoKeypointsJson({image}));
    }
  }
  KeypointFolderOptions views;
  views.layout = "view*_json";
  const std::vector<FrameDetections> back = ReadKeypointFolder(dir.path(), cameras, views);
  ASSERT_EQ(back.size(), detections.size());
  EXPECT_TRUE(back[3].views[2].empty());
  for (size_t f = 0; f < back.size(); ++f) {
    for (size_t v = 0; v < cameras.size(); ++v) {
      if (f == 3 && v == 2) continue;
      ASSERT_EQ(back[f].views[v].size(), 1u);
      for (int k = 0; k < kNumKeypoints; ++k) {
        EXPECT_NEAR(back[f].views[v][0][k].x, detections[f].views[v][0][k].x, 1e-6);
        EXPECT_NEAR(back[f].views[v][0][k].confidence, detections[f].views[v][0][k].confidence, 1e-6);
      }
    }
  }
  // COCO files, matched to the cameras by name (each camera's name in one file name).
  std::vector<Camera> reversed(cameras.rbegin(), cameras.rend());
  const std::vector<fs::path> entries = MatchCameraEntries(dir / "coco", reversed, "*");
  EXPECT_EQ(entries[0].filename(), "cam3.json");
  const std::vector<FrameDetections> coco = ReadKeypointFolder(dir / "coco", reversed);
  EXPECT_NEAR(coco[1].views[0][0][5].x, detections[1].views[3][0][5].x, 1e-6);  // COCO-17 has the shoulders
  const std::vector<FrameDetections> coco_frames = ReadKeypointFolder(dir / "coco_frames", cameras);
  ASSERT_EQ(coco_frames.size(), detections.size());
  EXPECT_TRUE(coco_frames[3].views[2].empty());
  EXPECT_NEAR(coco_frames[4].views[1][0][12].y, detections[4].views[1][0][12].y, 1e-6);
  // Errors name the folder and what is wrong.
  KeypointFolderOptions nothing;
  nothing.layout = "nothing*";
  std::string e = ErrorOf([&] { ReadKeypointFolder(dir.path(), cameras, nothing); });
  EXPECT_NE(e.find("0 entries match, for 4 cameras"), std::string::npos) << e;
  WriteFileAtomic(dir / "view1_json" / "notes.json", "{}");
  e = ErrorOf([&] { ReadKeypointFolder(dir.path(), cameras, views); });
  EXPECT_NE(e.find("notes.json"), std::string::npos) << e;
}

// HALPE_26 (told by its count) and BODY_25B (named: its count is BODY_25's) folders.
TEST(Joints3dIo, HalpeAndBody25bFoldersRead) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameDetections> detections = simulation::SimulateDetections(cameras, {simulation::WalkingFigure(3, 50)}, {});
  for (KeypointLayout layout : {KeypointLayout::kHalpe26, KeypointLayout::kBody25B}) {
    test::ScratchDir dir;
    for (size_t v = 0; v < cameras.size(); ++v) {
      fs::create_directories(dir / cameras[v].name);
      for (const FrameDetections& f : detections) {
        OpenPoseFrame frame;
        frame.layout = layout;
        for (const Keypoints18& k : f.views[v]) frame.people.push_back(FromD3pKeypoints(k, layout));
        WriteFileAtomic(dir / cameras[v].name / (std::to_string(f.frame) + ".json"), SerializeOpenPoseJson(frame));
      }
    }
    KeypointFolderOptions options;
    if (layout == KeypointLayout::kBody25B) options.keypoint_layout = layout;
    const std::vector<FrameDetections> back = ReadKeypointFolder(dir.path(), cameras, options);
    ASSERT_EQ(back.size(), 3u);
    for (int k : {0, 1, 5, 10, 17}) {
      if (k == 1 && layout == KeypointLayout::kBody25B) continue;  // BODY_25B has no neck: the shoulders' midpoint stands in
      EXPECT_NEAR(back[2].views[1][0][k].x, detections[2].views[1][0][k].x, 1e-6) << KeypointLayoutName(layout) << " " << k;
      EXPECT_NEAR(back[2].views[1][0][k].y, detections[2].views[1][0][k].y, 1e-6) << KeypointLayoutName(layout) << " " << k;
    }
  }
}

TEST(Joints3dIo, ThePlotIsAPicture) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  test::ScratchDir dir;
  WriteTriangulationPlot(dir / "plot.png", SomeJoints(cameras), 18);
  const cv::Mat image = cv::imread((dir / "plot.png").string());
  ASSERT_FALSE(image.empty());
  EXPECT_GE(image.cols, 600);
  EXPECT_GT(image.rows, 400);
}

}  // namespace
}  // namespace d3p
