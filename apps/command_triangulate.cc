#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "apps/cli.h"
#include "apps/commands.h"
#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/folder_lock.h"
#include "core/logging.h"
#include "core/session.h"
#include "groundtruth/joints3d.h"
#include "groundtruth/joints3d_io.h"
#include "groundtruth/people.h"
#include "groundtruth/triangulation_plot.h"

namespace d3p::cli {
namespace fs = std::filesystem;

namespace {

// Mean and 95th-percentile 3D error of the valid joints, against the frames of `truth` with the
// same ids.
std::string DescribeErrorAgainstTruth(const std::vector<FrameJoints>& joints,
                                      const std::vector<FrameJoints>& truth) {
  std::map<int64_t, const FrameJoints*> by_frame;
  for (const FrameJoints& f : truth) by_frame[f.frame] = &f;
  std::vector<double> errors;
  int compared = 0;
  for (const FrameJoints& f : joints) {
    const auto it = by_frame.find(f.frame);
    if (it == by_frame.end()) continue;
    for (int k = 0; k < kNumKeypoints; ++k) {
      if (!it->second->joints[k].valid()) continue;
      ++compared;
      if (f.joints[k].valid())
        errors.push_back(1000 * (f.joints[k].point - it->second->joints[k].point).norm());
    }
  }
  if (errors.empty()) return "against the truth: no frame in common\n";
  double sum = 0;
  for (double e : errors) sum += e;
  std::sort(errors.begin(), errors.end());
  char line[200];
  std::snprintf(line, sizeof(line),
                "against the truth: mean 3D error %.2f mm, 95th percentile %.2f mm, %zu of %d "
                "joints estimated\n",
                sum / static_cast<double>(errors.size()),
                errors[static_cast<size_t>(0.95 * static_cast<double>(errors.size() - 1))],
                errors.size(), compared);
  return line;
}

}  // namespace

int RunTriangulate(int argc, char** argv) {
  Command command(
      "triangulate",
      "Cross-validate and triangulate 2D joints of several calibrated views into 3D joints");
  std::string cameras_path, keypoints_dir, output, session_dir, keypoint_layout,
      person_rule = "most-views", truth_path;
  std::vector<double> near;
  double frame_rate = 50;
  Joints3dOptions options;
  KeypointFolderOptions folder;
  bool no_swaps = false, no_two_views = false, no_tracks = false;
  CLI::App& app = command.app();
  app.add_option("--cameras", cameras_path,
                 "Calibration: d3p JSON, mrcal, COLMAP, OpenCV or Pose2Sim TOML");
  app.add_option("--keypoints", keypoints_dir,
                 "Folder with one entry per camera: OpenPose JSON folders or COCO JSON files");
  app.add_option("--layout", folder.layout,
                 "Glob for the camera entries of the keypoint folder, e.g. 'cam*_json'")
      ->capture_default_str();
  app.add_option(
      "--keypoint-layout", keypoint_layout,
      "coco18 | body25 | body25b | halpe26 (default: as the files name it, else from the "
      "keypoint count; 25 keypoints from their geometry)");
  app.add_option("-o,--output", output,
                 "Output folder: joints3d.jsonl, joints3d.trc, joints3d.csv, triangulation.png "
                 "(--person all: joints3d_P<id>.* and triangulation_P<id>.png)");
  app.add_option(
      "--session", session_dir,
      "Session folder: calib/cameras.json and keypoints2d/ in, groundtruth/ and reports/ out");
  app.add_option("--fps", frame_rate,
                 "Frame rate for the TRC and CSV times (default: the session's, else 50)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threshold", options.cross_validation.threshold_px,
                 "Cross-validation threshold (px)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--min-confidence", options.min_confidence,
                 "Detections below this confidence are not used")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--sigma", options.detection_sigma_px, "Detection noise at confidence 1 (px, 1σ)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-previous-distance", options.cross_validation.max_previous_distance_m,
                 "The previous-frame fallback takes a pair only this near the previous joint (m)")
      ->capture_default_str();
  app.add_option("--track-step", options.track_step_m,
                 "Where only pairs agree, a track of pairs takes a point this near its last, per "
                 "frame since (m; 0.1 is 5 m/s at 50 fps)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--min-ray-angle", options.triangulation.min_ray_angle_deg,
                 "Rays meeting at less than this are degenerate (deg)")
      ->capture_default_str();
  app.add_option("--max-gap", options.repair.max_gap_frames,
                 "Interpolate gaps up to this many frames")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--no-swap-repair", no_swaps, "Do not repair left/right swaps");
  app.add_flag("--no-two-views", no_two_views,
               "Do not accept a lone pair of agreeing views (status two_views)");
  app.add_flag("--no-tracks", no_tracks,
               "Where only pairs of views agree, take the pair nearest the previous frame's joint "
               "(the paper's rule) instead of the pair on the longest track through the take");
  app.add_option("--person", person_rule,
                 "Which person is the subject: most-views | nearest (to --near) | all (every "
                 "person, each with an id kept across frames: joints3d_P<id>.*)")
      ->capture_default_str()
      ->check(CLI::IsMember({"most-views", "nearest", "all"}));
  app.add_option(
      "--truth", truth_path,
      "True joints (joints3d.jsonl, as `d3p studio simulate` writes): print the 3D error");
  app.add_option("--near", near, "Floor point X,Y (m) for --person nearest")
      ->delimiter(',')
      ->expected(2);
  return command.Run(argc, argv, [&] {
    const bool from_session = !session_dir.empty();
    if (from_session == !(cameras_path.empty() && keypoints_dir.empty())) {
      throw CLI::ValidationError("give --session, or --cameras, --keypoints and -o");
    }
    if (!from_session && (cameras_path.empty() || keypoints_dir.empty() || output.empty())) {
      throw CLI::ValidationError("--cameras, --keypoints and -o are needed together");
    }
    if (!keypoint_layout.empty()) {
      folder.keypoint_layout = ParseKeypointLayout(keypoint_layout);
      if (!folder.keypoint_layout)
        throw CLI::ValidationError("--keypoint-layout: unknown layout '" + keypoint_layout + "'");
    }
    options.repair.fix_swaps = !no_swaps;
    options.cross_validation.two_views = !no_two_views;
    options.track_pairs = !no_tracks;
    options.person.rule = person_rule == "nearest" ? PersonRule::kNearest : PersonRule::kMostViews;
    if (person_rule == "all" && !near.empty())
      throw CLI::ValidationError("--near goes with --person nearest, not --person all");
    if (!near.empty()) options.person.near_xy = {near[0], near[1]};
    std::string why;
    if (!options.Check(&why)) throw CLI::ValidationError(why);

    std::optional<Session> session;
    std::vector<Camera> cameras;
    fs::path joints_path, report_path;
    if (from_session) {
      session = Session::Open(session_dir);
      cameras = SessionCameras(*session);
      keypoints_dir = (session->root() / "keypoints2d").string();
      if (app.count("--fps") == 0) frame_rate = session->frame_rate();
      joints_path = session->Joints3dPath();
      report_path = session->ReportsDir() / "triangulation.png";
    } else {
      cameras = ReadCameras(cameras_path);
      joints_path = fs::path(output) / "joints3d.jsonl";
      report_path = fs::path(output) / "triangulation.png";
    }
    CheckCameraNames(cameras, from_session ? session_dir : cameras_path, CameraNameUse::kMatch);
    if (cameras.size() < 2) {
      ThrowInputError(from_session ? session_dir : cameras_path, "cameras",
                      "triangulation needs at least 2 cameras", std::to_string(cameras.size()));
    }
    D3P_LOG(kInfo) << "frame rate " << FormatDouble(frame_rate)
                   << " fps for the TRC and CSV times ("
                   << (app.count("--fps") ? "--fps"
                       : from_session     ? "the session's"
                                          : "the default: give --fps for the recording's")
                   << ")";
    CameraEntries matched;
    KeypointFolderReport read;
    const std::vector<FrameDetections> frames =
        ReadKeypointFolder(keypoints_dir, cameras, folder, &matched, &read);
    D3P_LOG(kInfo) << read.Describe();
    if (frames.empty())
      ThrowInputError(keypoints_dir, "keypoints", "holds no frames", keypoints_dir);
    const bool by_order = matched.match == CameraMatch::kBySortedOrder;
    if (by_order) {
      D3P_LOG(kWarning) << keypoints_dir << ": the cameras' names pick no entry each, so the "
                        << "entries are taken in order: " << matched.Describe(cameras)
                        << "; name the entries after the cameras to be sure";
    } else {
      D3P_LOG(kInfo) << "keypoints by camera name: " << matched.Describe(cameras);
    }
    // One writer, once the inputs are read: the session (its manifest records the command) or
    // the output folder.
    const FolderLock lock(from_session ? fs::path(session_dir) : fs::path(output),
                          "d3p triangulate");
    // One subject, or every person (ids from 1, in order of first appearance).
    std::vector<PersonJoints> people;
    int left_out = 0;
    if (person_rule == "all") {
      people = TriangulatePeople(cameras, frames, options, {}, command.Progress(), &left_out);
    } else {
      people.push_back({0, TriangulateSequence(cameras, frames, options, command.Progress())});
    }
    // With the entries taken in order, a camera whose detections hardly any
    // joint confirmed by three views uses (its rays agree with no two others
    // but by chance) is likely paired with another camera's detections; a
    // pair alone can agree with wrong detections (mirror-placed cameras).
    std::vector<int> used(cameras.size(), 0), detected(cameras.size(), 0);
    for (const PersonJoints& person : people) {
      for (const FrameJoints& f : person.frames) {
        for (const JointEstimate& j : f.joints) {
          const bool confirmed =
              j.status == JointStatus::kAllViews || j.status == JointStatus::kSubset;
          for (size_t v = 0; v < cameras.size(); ++v) {
            used[v] += confirmed && (j.views_used >> v & 1);
            detected[v] += j.views_detected >> v & 1;
          }
        }
      }
    }
    std::string unused;
    for (size_t v = 0; v < cameras.size(); ++v) {
      if (detected[v] > 0 && used[v] < 0.1 * detected[v])
        unused += (unused.empty() ? "" : ", ") + cameras[v].name + " (" + std::to_string(used[v]) +
                  " of its " + std::to_string(detected[v]) + " detections)";
    }
    if (by_order && !unused.empty()) {
      ThrowInputError(keypoints_dir, "keypoints",
                      "hardly any joint triangulates from three views with " + unused +
                          " with the entries taken in order (" + matched.Describe(cameras) +
                          "): they are likely not these cameras' detections; name each entry "
                          "after its camera");
    }

    std::vector<std::string> names;
    for (const Camera& c : cameras) names.push_back(c.name);
    fs::create_directories(joints_path.parent_path());
    fs::create_directories(report_path.parent_path());
    std::cout << cameras.size() << " cameras, " << frames.size() << " frames ("
              << frames.front().frame << "–" << frames.back().frame << ")\n";
    if (person_rule == "all") {
      std::cout << people.size() << " people";
      if (left_out)
        std::cout << " (" << left_out << " more seen in fewer than " << PeopleOptions{}.min_frames
                  << " frames left out)";
      std::cout << "\n";
    }
    // Person k's files carry _P<k> in their names.
    for (const PersonJoints& person : people) {
      const std::string suffix = person.id ? "_P" + std::to_string(person.id) : "";
      auto named = [&](const fs::path& path, const std::string& extension) {
        return path.parent_path() / (path.stem().string() + suffix + extension);
      };
      const fs::path jsonl = named(joints_path, ".jsonl"), trc = named(joints_path, ".trc"),
                     csv = named(joints_path, ".csv"), plot = named(report_path, ".png");
      const std::vector<FrameJoints>& joints = person.frames;
      WriteJoints3dJsonl(jsonl, joints, names);
      WriteFileAtomic(trc, SerializeTrc(joints, frame_rate, trc.filename().string()));
      WriteFileAtomic(csv, SerializeJointsCsv(joints, frame_rate));
      WriteTriangulationPlot(plot, joints, options.cross_validation.threshold_px);
      if (person.id)
        std::cout << "person " << person.id << ": frames " << joints.front().frame << "–"
                  << joints.back().frame << "\n";
      std::cout << Summarize(joints).BriefReport() << "wrote " << jsonl.string() << ", "
                << trc.string() << ", " << csv.string() << " and " << plot.string() << "\n";
      if (!truth_path.empty())
        std::cout << DescribeErrorAgainstTruth(joints, ReadJoints3dJsonl(truth_path, names));
    }
    command.WriteEffectiveConfigBeside(joints_path);
    if (session)
      session->RecordCommand({command.name(), std::vector<std::string>(argv + 1, argv + argc),
                              command.EffectiveConfig(), "", ""});
  });
}

}  // namespace d3p::cli
