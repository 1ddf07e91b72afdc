#include "groundtruth/joints3d_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "core/error.h"
#include "core/file_io.h"
#include "groundtruth/triangulation_plot.h"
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
  return TriangulateSequence(
      cameras, simulation::SimulateDetections(cameras, {simulation::WalkingFigure(40, 50)}, noise),
      {});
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
        EXPECT_TRUE(
            a.reprojection_error_px[v] == b.reprojection_error_px[v] ||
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
  EXPECT_EQ(lines[2], "50\t50\t40\t18\tm\t50\t1\t40");  // OpenSim's first frame is 1
  EXPECT_EQ(lines[5], "");
  // Frame 10's nose in Y-up order: (y, z, x) of the world point.
  std::istringstream row(lines[6 + 10]);
  double frame, time, x, y, z;
  row >> frame >> time >> x >> y >> z;
  const Eigen::Vector3d nose = frames[10].joints[0].point;
  EXPECT_EQ(frame, 11);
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
  const std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(6, 50)}, {});
  test::ScratchDir dir;
  for (size_t v = 0; v < cameras.size(); ++v) {
    const fs::path folder = dir / ("view" + std::to_string(v + 1) + "_json");
    fs::create_directories(folder);
    std::vector<CocoImageKeypoints> coco;
    for (const FrameDetections& f : detections) {
      if (f.frame == 3 && v == 2) continue;  // a frame this camera lacks
      OpenPoseFrame frame;
      frame.layout = KeypointLayout::kBody25;
      for (const Keypoints18& k : f.views[v])
        frame.people.push_back(FromD3pKeypoints(k, KeypointLayout::kBody25));
      WriteFileAtomic(
          folder / ("run_" + std::to_string(1000 + f.frame).substr(1) + "_keypoints.json"),
          SerializeOpenPoseJson(frame));
      CocoImageKeypoints image;
      image.image_id = f.frame;
      for (const Keypoints18& k : f.views[v])
        image.people.push_back(FromD3pKeypoints(k, KeypointLayout::kCoco17));
      coco.push_back(image);
    }
    fs::create_directories(dir / "coco");
    WriteFileAtomic(dir / "coco" / (cameras[v].name + ".json"), SerializeCocoKeypointsJson(coco));
    // COCO per frame, in a folder per camera.
    for (const CocoImageKeypoints& image : coco) {
      fs::create_directories(dir / "coco_frames" / cameras[v].name);
      WriteFileAtomic(dir / "coco_frames" / cameras[v].name /
                          ("frame" + std::to_string(image.image_id) + ".json"),
                      SerializeCocoKeypointsJson({image}));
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
        EXPECT_NEAR(back[f].views[v][0][k].confidence, detections[f].views[v][0][k].confidence,
                    1e-6);
      }
    }
  }
  // COCO files, matched to the cameras by name (each camera's name in one file name).
  std::vector<Camera> reversed(cameras.rbegin(), cameras.rend());
  const CameraEntries entries = MatchCameraEntries(dir / "coco", reversed, "*");
  EXPECT_EQ(entries.match, CameraMatch::kByName);
  EXPECT_EQ(entries.entries[0].filename(), "cam3.json");
  const std::vector<FrameDetections> coco = ReadKeypointFolder(dir / "coco", reversed);
  EXPECT_NEAR(coco[1].views[0][0][5].x, detections[1].views[3][0][5].x,
              1e-6);  // COCO-17 has the shoulders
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

// Writes `detections` as OpenPose folders in `layout`, one per camera, as
// OpenPose itself writes them: without d3p's layout field.
void WriteOpenPoseFolders(const fs::path& dir, const std::vector<Camera>& cameras,
                          const std::vector<FrameDetections>& detections, KeypointLayout layout) {
  for (size_t v = 0; v < cameras.size(); ++v) {
    fs::create_directories(dir / cameras[v].name);
    for (const FrameDetections& f : detections) {
      OpenPoseFrame frame;
      frame.layout = layout;
      for (const Keypoints18& k : f.views[v]) frame.people.push_back(FromD3pKeypoints(k, layout));
      nlohmann::json doc = nlohmann::json::parse(SerializeOpenPoseJson(frame));
      doc.erase("d3p_keypoint_layout");
      WriteFileAtomic(dir / cameras[v].name / (std::to_string(f.frame) + ".json"), doc.dump());
    }
  }
}

// HALPE_26 (told by its count) and BODY_25B (named: its count is BODY_25's) folders.
TEST(Joints3dIo, HalpeAndBody25bFoldersRead) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(3, 50)}, {});
  for (KeypointLayout layout : {KeypointLayout::kHalpe26, KeypointLayout::kBody25B}) {
    test::ScratchDir dir;
    WriteOpenPoseFolders(dir.path(), cameras, detections, layout);
    KeypointFolderOptions options;
    if (layout == KeypointLayout::kBody25B) options.keypoint_layout = layout;
    const std::vector<FrameDetections> back = ReadKeypointFolder(dir.path(), cameras, options);
    ASSERT_EQ(back.size(), 3u);
    for (int k : {0, 1, 5, 10, 17}) {
      if (k == 1 && layout == KeypointLayout::kBody25B)
        continue;  // BODY_25B has no neck: the shoulders' midpoint stands in
      EXPECT_NEAR(back[2].views[1][0][k].x, detections[2].views[1][0][k].x, 1e-6)
          << KeypointLayoutName(layout) << " " << k;
      EXPECT_NEAR(back[2].views[1][0][k].y, detections[2].views[1][0][k].y, 1e-6)
          << KeypointLayoutName(layout) << " " << k;
    }
  }
}

// Detections as a detector gives them (σ 2 px, 10% outliers, 5% missed, a
// second person in some views), in each 25-keypoint layout: read without
// options, each is recognised and reads back to the same keypoints.
TEST(Joints3dIo, Body25AndBody25bAreToldApartByTheirGeometry) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  simulation::DetectionNoiseOptions noise;
  noise.spurious_rate = 0.2;
  const std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(20, 50)}, noise);
  for (KeypointLayout layout : {KeypointLayout::kBody25, KeypointLayout::kBody25B}) {
    test::ScratchDir dir;
    WriteOpenPoseFolders(dir.path(), cameras, detections, layout);
    KeypointFolderReport report;
    const std::vector<FrameDetections> back =
        ReadKeypointFolder(dir.path(), cameras, {}, nullptr, &report);
    EXPECT_EQ(report.layout.rfind(std::string(KeypointLayoutName(layout)) + " (recognised", 0), 0u)
        << report.layout;
    ASSERT_EQ(back.size(), detections.size());
    const Keypoint2D& nose = back[7].views[2][0][0];
    EXPECT_NEAR(nose.x, detections[7].views[2][0][0].x, 1e-6) << KeypointLayoutName(layout);
    EXPECT_NEAR(nose.y, detections[7].views[2][0][0].y, 1e-6) << KeypointLayoutName(layout);
  }
}

// Detections whose keypoints 0, 1, 2, 5 and 6 are never confident give no
// evidence; a folder of half one layout and half the other contradicts
// itself: both are refused with the option to name.
TEST(Joints3dIo, AnAmbiguous25KeypointFolderIsRefusedNamingTheOption) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(6, 50)}, {});
  {
    std::vector<FrameDetections> faceless = detections;
    for (FrameDetections& f : faceless) {
      for (auto& view : f.views) {
        for (Keypoints18& k : view) {
          for (int i : {0, 1, 2, 5, 14, 15}) k[size_t(i)].confidence = 0;
        }
      }
    }
    test::ScratchDir dir;
    WriteOpenPoseFolders(dir.path(), cameras, faceless, KeypointLayout::kBody25);
    const std::string e = ErrorOf([&] { ReadKeypointFolder(dir.path(), cameras, {}); });
    EXPECT_NE(e.find(dir.path().string()), std::string::npos) << e;
    EXPECT_NE(e.find("--keypoint-layout body25 or body25b"), std::string::npos) << e;
    EXPECT_NE(e.find("0 people look like BODY_25"), std::string::npos) << e;
    KeypointFolderOptions named;
    named.keypoint_layout = KeypointLayout::kBody25;
    EXPECT_EQ(ReadKeypointFolder(dir.path(), cameras, named).size(), 6u);
  }
  test::ScratchDir dir;
  const std::vector<FrameDetections> first(detections.begin(), detections.begin() + 3),
      second(detections.begin() + 3, detections.end());
  WriteOpenPoseFolders(dir.path(), cameras, first, KeypointLayout::kBody25);
  WriteOpenPoseFolders(dir.path(), cameras, second, KeypointLayout::kBody25B);
  const std::string e = ErrorOf([&] { ReadKeypointFolder(dir.path(), cameras, {}); });
  EXPECT_NE(e.find("--keypoint-layout"), std::string::npos) << e;
}

// What OpenPose and Pose2Sim write besides detections: placeholder people
// with "pose_keypoints_2d": [], people with every keypoint at 0, person ids
// as arrays, a frame one camera has no file for.
TEST(Joints3dIo, EmptyAndUndetectedPeopleAreSkippedAndCounted) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(4, 50)}, {});
  test::ScratchDir dir;
  WriteOpenPoseFolders(dir.path(), cameras, detections, KeypointLayout::kBody25B);
  const fs::path file = dir / cameras[0].name / "1.json";
  nlohmann::json doc = nlohmann::json::parse(ReadTextFile(file));
  nlohmann::json empty = doc["people"][0];
  empty["pose_keypoints_2d"] = nlohmann::json::array();
  empty["person_id"] = {-1};
  nlohmann::json zeros = doc["people"][0];
  for (auto& value : zeros["pose_keypoints_2d"]) value = 0.0;
  doc["people"].insert(doc["people"].begin(), empty);
  doc["people"].push_back(empty);
  doc["people"].push_back(zeros);
  WriteFileAtomic(file, doc.dump());
  fs::remove(dir / cameras[2].name / "3.json");
  KeypointFolderOptions options;
  options.keypoint_layout = KeypointLayout::kBody25B;
  KeypointFolderReport report;
  const std::vector<FrameDetections> back =
      ReadKeypointFolder(dir.path(), cameras, options, nullptr, &report);
  EXPECT_EQ(report.empty_people, 2);
  EXPECT_EQ(report.undetected_people, 1);
  EXPECT_NE(report.Describe().find("2 empty person entries skipped"), std::string::npos);
  ASSERT_EQ(back.size(), 4u);
  ASSERT_EQ(back[1].views[0].size(), 1u);  // the real detection only
  EXPECT_NEAR(back[1].views[0][0][0].x, detections[1].views[0][0][0].x, 1e-6);
  EXPECT_TRUE(back[3].views[2].empty());
  EXPECT_EQ(back[3].views[1].size(), 1u);
}

// Frames of known reprojection errors and statuses for the plot: every
// joint seen by views 0 and 1 of four, with errors (first, second) px, or by
// no view where `errors` gives nullopt.
std::vector<FrameJoints> PlotFrames(
    int count, const std::function<std::optional<std::pair<double, double>>(int)>& errors,
    const std::function<JointStatus(int frame, int joint)>& status) {
  std::vector<FrameJoints> frames(count);
  for (int i = 0; i < count; ++i) {
    frames[i].frame = 100 + i;
    frames[i].person.assign(4, 0);
    frames[i].swapped.assign(4, 0);
    const auto e = errors(i);
    for (int k = 0; k < kNumKeypoints; ++k) {
      JointEstimate& j = frames[i].joints[k];
      j.status = status(i, k);
      j.reprojection_error_px.assign(4, NAN);
      if (!e) continue;
      j.views_used = j.views_detected = 0b11;
      j.reprojection_error_px[0] = e->first;
      j.reprojection_error_px[1] = e->second;
    }
  }
  return frames;
}

cv::Mat Plot(const std::vector<FrameJoints>& frames, double threshold_px) {
  test::ScratchDir dir;
  WriteTriangulationPlot(dir / "plot.png", frames, threshold_px);
  return cv::imread((dir / "plot.png").string(), cv::IMREAD_COLOR);
}

// The plot's layout as groundtruth/triangulation_plot.cc draws it: the error panel
// (260 px high, 40 px from the top) and the status strip below it (a 14 px
// row per joint), both 130 px from the left and 3 px per frame wide (at
// least 600); the panel's scale tops at max(1.5 × threshold, largest error).
struct PlotLayout {
  int frames;
  double top_error;
  static constexpr int kLeft = 130, kTop = 40, kPanel = 260, kStrip = 40 + 260 + 40, kRow = 14;
  int width() const { return std::clamp(3 * frames, 600, 1800); }
  int Column(int frame) const { return kLeft + static_cast<int>((frame + 0.5) * width() / frames); }
  int Row(double error_px) const {
    return kTop + kPanel - static_cast<int>(error_px / top_error * kPanel);
  }
  int StripRow(int joint) const { return kStrip + joint * kRow + kRow / 2 - 1; }
};

bool IsWhite(const cv::Vec3b& c) { return c == cv::Vec3b(255, 255, 255); }
bool IsBlue(const cv::Vec3b& c) { return c[0] - c[2] > 60; }  // the mean error's curve (BGR)
bool IsRed(const cv::Vec3b& c) {
  return c[2] - c[0] > 60;
}  // the largest error's curve and the threshold line

// Whether a pixel within ±2 rows of `row` in column `x` passes `test`.
bool Near(const cv::Mat& image, int x, int row, bool (*test)(const cv::Vec3b&)) {
  for (int y = row - 2; y <= row + 2; ++y) {
    if (test(image.at<cv::Vec3b>(y, x))) return true;
  }
  return false;
}

// The rows of column `x` inside the error panel (its frame excluded) that are not white.
std::vector<int> InkInPanel(const cv::Mat& image, int x) {
  std::vector<int> rows;
  for (int y = PlotLayout::kTop + 1; y < PlotLayout::kTop + PlotLayout::kPanel; ++y) {
    if (!IsWhite(image.at<cv::Vec3b>(y, x))) rows.push_back(y);
  }
  return rows;
}

TEST(Joints3dIo, ThePlotDrawsTheDataWhereItBelongs) {
  // 100 frames: errors (3, 21) px (mean 12, max 21) in the first half and
  // (2, 6) px (mean 4, max 6) in the second, no view used in frames 40-44;
  // joint k's status is status k mod 5 in the first half, all_views in the
  // second but joint 3's, missing. Threshold 20 px: the scale tops at 30 px.
  const int n = 100;
  const auto errors = [](int i) -> std::optional<std::pair<double, double>> {
    if (i >= 40 && i < 45) return std::nullopt;
    return i < 50 ? std::pair(3.0, 21.0) : std::pair(2.0, 6.0);
  };
  const auto status = [](int i, int k) {
    if (i < 50) return static_cast<JointStatus>(k % kNumJointStatuses);
    return k == 3 ? JointStatus::kMissing : JointStatus::kAllViews;
  };
  const std::vector<FrameJoints> frames = PlotFrames(n, errors, status);
  const cv::Mat image = Plot(frames, 20);
  ASSERT_FALSE(image.empty());
  const PlotLayout layout{n, 30.0};
  EXPECT_EQ(image.cols, PlotLayout::kLeft + layout.width() + 20);
  EXPECT_EQ(image.rows, PlotLayout::kStrip + kNumKeypoints * PlotLayout::kRow + 40);

  // The curves at the height of their values, and nothing at the other half's.
  const int first = layout.Column(20), second = layout.Column(70);
  EXPECT_TRUE(Near(image, first, layout.Row(12), IsBlue));
  EXPECT_TRUE(Near(image, first, layout.Row(21), IsRed));
  EXPECT_TRUE(Near(image, second, layout.Row(4), IsBlue));
  EXPECT_TRUE(Near(image, second, layout.Row(6), IsRed));
  for (const auto& [x, rows] :
       {std::pair(first, std::vector<int>{layout.Row(12), layout.Row(21)}),
        std::pair(second, std::vector<int>{layout.Row(4), layout.Row(6)})}) {
    // All the ink in the column is the two curves and the threshold line.
    std::vector<int> expected = rows;
    expected.push_back(layout.Row(20));
    for (int y : InkInPanel(image, x)) {
      EXPECT_TRUE(std::any_of(expected.begin(), expected.end(),
                              [&](int r) { return std::abs(y - r) <= 2; }))
          << "ink at column " << x << ", row " << y;
    }
  }
  // Frames without views leave a gap in both curves: only the threshold line there.
  for (int y : InkInPanel(image, layout.Column(42)))
    EXPECT_LE(std::abs(y - layout.Row(20)), 2) << "row " << y;
  EXPECT_TRUE(Near(image, layout.Column(42), layout.Row(20), IsRed));

  // The status strip: each cell has its status's colour, as the legend
  // above the strip shows it (a square per status, in status order, found
  // as the runs of one colour at least 12 px wide along the legend's row).
  std::vector<cv::Vec3b> legend;
  const int legend_row = PlotLayout::kStrip - 16;
  for (int x = PlotLayout::kLeft, run = 0; x < PlotLayout::kLeft + layout.width(); ++x) {
    const cv::Vec3b c = image.at<cv::Vec3b>(legend_row, x);
    run = !IsWhite(c) && c == image.at<cv::Vec3b>(legend_row, x - 1) ? run + 1 : 0;
    if (run == 11) legend.push_back(c);
  }
  ASSERT_EQ(legend.size(), size_t{kNumJointStatuses});
  for (int s = 0; s < kNumJointStatuses; ++s) {
    for (int t = 0; t < s; ++t)
      EXPECT_NE(legend[t], legend[s]) << "statuses " << t << " and " << s << " look alike";
  }
  for (int i : {0, 20, 49, 50, 70, 99}) {
    for (int k = 0; k < kNumKeypoints; ++k) {
      EXPECT_EQ(image.at<cv::Vec3b>(layout.StripRow(k), layout.Column(i)),
                legend[static_cast<int>(status(i, k))])
          << "frame " << i << ", joint " << KeypointNames()[k];
    }
  }

  // Other data in frames 60-69 only (errors (10, 25), and joint 5 from the
  // previous frame): the picture changes there and nowhere else.
  const cv::Mat other =
      Plot(PlotFrames(
               n,
               [&](int i) -> std::optional<std::pair<double, double>> {
                 return i >= 60 && i < 70 ? std::pair(10.0, 25.0) : errors(i);
               },
               [&](int i, int k) {
                 return i >= 60 && i < 70 && k == 5 ? JointStatus::kPreviousFrame : status(i, k);
               }),
           20);
  ASSERT_EQ(other.size(), image.size());
  int changed_panel = 0, changed_row = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (image.at<cv::Vec3b>(y, x) == other.at<cv::Vec3b>(y, x)) continue;
      const bool in_frames = x >= layout.Column(59) - 2 && x <= layout.Column(70) + 2;
      const bool in_panel = y > PlotLayout::kTop && y < PlotLayout::kTop + PlotLayout::kPanel;
      const bool in_row = y >= PlotLayout::kStrip + 5 * PlotLayout::kRow &&
                          y < PlotLayout::kStrip + 6 * PlotLayout::kRow;
      EXPECT_TRUE(in_frames && (in_panel || in_row))
          << "changed pixel at (" << x << ", " << y << ")";
      if (HasFailure()) return;
      changed_panel += in_panel;
      changed_row += in_row;
    }
  }
  EXPECT_GT(changed_panel, 20);
  EXPECT_GT(changed_row, 20);
  EXPECT_TRUE(Near(other, layout.Column(65), layout.Row(17.5), IsBlue));
  EXPECT_TRUE(Near(other, layout.Column(65), layout.Row(25), IsRed));
  EXPECT_EQ(other.at<cv::Vec3b>(layout.StripRow(5), layout.Column(65)),
            legend[static_cast<int>(JointStatus::kPreviousFrame)]);
}

TEST(Joints3dIo, ThePlotOfASequenceDrawsItsErrorCurve) {
  // The pipeline's own output (statuses and errors as they come) plots too:
  // the mean error's curve (the only blue ink) runs across the panel.
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const cv::Mat image = Plot(SomeJoints(cameras), 18);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, PlotLayout::kLeft + 600 + 20);
  int columns = 0, with_curve = 0;
  for (int x = PlotLayout::kLeft + 20; x < PlotLayout::kLeft + 580; x += 10, ++columns) {
    bool blue = false;
    for (int y : InkInPanel(image, x)) blue |= IsBlue(image.at<cv::Vec3b>(y, x));
    with_curve += blue;
  }
  EXPECT_EQ(with_curve, columns);
}

}  // namespace
}  // namespace d3p

namespace d3p {
namespace {

TEST(Joints3dIo, CameraNamesPickTheirEntryAsAWholeWordInNaturalOrder) {
  test::ScratchDir dir;
  std::vector<Camera> cameras;
  std::mt19937 rng(3);
  for (int i = 1; i <= 12; ++i) {
    cameras.push_back(test::RandomCamera(rng, DistortionModel::kNone, "cam" + std::to_string(i)));
    fs::create_directories(dir / ("cam" + std::to_string(i) + "_json"));
  }
  // "cam1" is not in "cam10_json": a substring match would give up and pair by order.
  const CameraEntries named = MatchCameraEntries(dir.path(), cameras, "*");
  EXPECT_EQ(named.match, CameraMatch::kByName);
  for (int i = 0; i < 12; ++i)
    EXPECT_EQ(named.entries[i].filename(), cameras[i].name + "_json") << named.Describe(cameras);
  // Names that decide nothing: natural order, cam2 before cam10, and said so.
  std::vector<Camera> unnamed = cameras;
  for (size_t i = 0; i < unnamed.size(); ++i) unnamed[i].name = "view" + std::to_string(i);
  const CameraEntries ordered = MatchCameraEntries(dir.path(), unnamed, "*");
  EXPECT_EQ(ordered.match, CameraMatch::kBySortedOrder);
  EXPECT_EQ(ordered.entries[1].filename(), "cam2_json");
  EXPECT_EQ(ordered.entries[9].filename(), "cam10_json");
  EXPECT_NE(ordered.Describe(unnamed).find("view1 <- cam2_json"), std::string::npos);
}

}  // namespace
}  // namespace d3p
