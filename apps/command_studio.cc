#include <bit>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/model_location.h"
#include "core/camera_formats.h"
#include "core/file_io.h"
#include "core/folder_lock.h"
#include "core/image_files.h"
#include "core/progress.h"
#include "core/session.h"
#include "groundtruth/joints3d_io.h"
#include "iuv_render/label_renderer.h"
#include "simulation/studio.h"

namespace d3p::cli {
namespace fs = std::filesystem;

namespace {

// The true joints as a joints3d.jsonl (every joint valid, no views).
std::vector<FrameJoints> TruthFrames(const std::vector<simulation::Skeleton18>& subject,
                                     int num_views) {
  std::vector<FrameJoints> out(subject.size());
  for (size_t f = 0; f < subject.size(); ++f) {
    out[f].frame = static_cast<int64_t>(f);
    out[f].person.assign(num_views, 0);
    out[f].swapped.assign(num_views, 0);
    for (int k = 0; k < kNumKeypoints; ++k) {
      out[f].joints[k].status = JointStatus::kAllViews;
      out[f].joints[k].point = subject[f][k];
      out[f].joints[k].reprojection_error_px.assign(num_views, NAN);
    }
  }
  return out;
}

}  // namespace

int RunStudioSimulate(int argc, char** argv) {
  Command command(
      "studio simulate",
      "Write a synthetic studio recording: cameras, noisy 2D detections and the true 3D joints");
  std::string output, bvh, model_path, layout = "session";
  simulation::StudioOptions studio;
  simulation::DetectionNoiseOptions noise;
  noise.swap_view = 2;
  int frames = 200;
  double frame_rate = 50;
  bool second_person = false;
  CLI::App& app = command.app();
  app.add_option("output", output, "Folder to create")->required();
  app.add_option("--layout", layout,
                 "session (d3p session folder) | pose2sim (Calib.toml + pose/camXX_json/, BODY_25)")
      ->capture_default_str()
      ->check(CLI::IsMember({"session", "pose2sim"}));
  app.add_option("--cameras", studio.num_cameras, "Cameras on the ring through the room's corners")
      ->capture_default_str()
      ->check(CLI::Range(2, 32));
  app.add_option("--frames", frames, "Frames to simulate")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--fps", frame_rate, "Frame rate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--bvh", bvh,
                 "Drive the body model with this BVH clip (default: a kinematic walking figure)");
  AddModelOption(app, &model_path, "Body model for --bvh");
  app.add_option("--seed", noise.seed, "Seed of the detection noise")->capture_default_str();
  app.add_option("--camera-seed", studio.seed, "Seed of the cameras' small differences")
      ->capture_default_str();
  app.add_option("--sigma", noise.sigma_px, "Gaussian pixel noise (1σ)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--outliers", noise.outlier_rate, "Share of keypoints moved 50-200 px")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--miss", noise.miss_rate, "Share of keypoints not detected")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--swap-view", noise.swap_view,
                 "View whose detector swaps left and right (-1: none)")
      ->capture_default_str();
  app.add_option("--swap-rate", noise.swap_rate, "Share of that view's frames swapped")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--spurious", noise.spurious_rate,
                 "Chance per view and frame of a person seen in that view only")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--second-person", second_person,
               "A second real person walks the same path half a lap behind");
  ShapeOption shape_option;
  shape_option.Add(app, "--shape", "The subject's shape with --bvh (default: the mean body)");
  bool masks = false;
  app.add_flag("--masks", masks,
               "With --bvh: the subject's silhouette per camera and frame (masks/<camera>/, "
               "session layout), the true poses (truth/poses.jsonl) and shape (truth/shape.json)");
  int step = 1;
  app.add_option("--step", step, "With --bvh: use every n-th frame of the clip")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  return command.Run(argc, argv, [&] {
    if (masks && (bvh.empty() || layout != "session"))
      throw CLI::ValidationError("--masks needs --bvh and the session layout");
    if (!shape_option.path.empty() && bvh.empty())
      throw CLI::ValidationError("--shape needs --bvh");
    if (noise.swap_view >= studio.num_cameras)
      throw CLI::ValidationError("--swap-view " + std::to_string(noise.swap_view) + " of " +
                                 std::to_string(studio.num_cameras) + " cameras");
    std::vector<Camera> cameras = simulation::StudioCameras(studio);
    // Pose2Sim's own names (cam01, cam02, ...): its folders, cam01_json, then match by name.
    if (layout != "session") {
      for (size_t v = 0; v < cameras.size(); ++v) {
        char name[32];
        std::snprintf(name, sizeof(name), "cam%02zu", v + 1);
        cameras[v].name = name;
      }
    }
    std::vector<std::vector<simulation::Skeleton18>> people;
    std::optional<BodyModel> model;
    BodyParameters shape;
    simulation::BodyMotion motion;
    if (bvh.empty()) {
      people.push_back(simulation::WalkingFigure(frames, frame_rate));
    } else {
      model = LoadBodyModel(model_path);
      if (!shape_option.path.empty()) shape = shape_option.Read(*model);
      motion = simulation::BodyModelPoses(*model, shape, bvh, frames, step);
      people.push_back(motion.keypoints);
      frames = static_cast<int>(people[0].size());
    }
    if (second_person) people.push_back(simulation::WalkingFigure(frames, frame_rate, 3.14159));
    simulation::DetectionTruth truth;
    const std::vector<FrameDetections> detections =
        simulation::SimulateDetections(cameras, people, noise, &truth);

    std::vector<std::string> names;
    for (const Camera& c : cameras) names.push_back(c.name);
    fs::path truth_dir = fs::path(output) / "truth";
    const FolderLock lock(output, "d3p studio simulate");
    if (layout == "session") {
      SessionOptions s;
      s.cameras = names;
      s.frame_rate = frame_rate;
      Session session = Session::Create(output, s);
      WriteCameras(session.CamerasPath(), cameras);
      for (const FrameDetections& f : detections) {
        for (size_t v = 0; v < cameras.size(); ++v) {
          OpenPoseFrame frame;
          for (const Keypoints18& k : f.views[v])
            frame.people.push_back(FromD3pKeypoints(k, KeypointLayout::kCoco18));
          const fs::path path = session.KeypointsPath(names[v], f.frame);
          fs::create_directories(path.parent_path());
          WriteFileAtomic(path, SerializeOpenPoseJson(frame));
        }
      }
      session.RecordCommand({command.name(), std::vector<std::string>(argv + 1, argv + argc),
                             command.EffectiveConfig(), "", ""});
    } else {
      fs::create_directories(output);
      WriteCameras(fs::path(output) / "Calib.toml", cameras, CameraFileFormat::kPose2SimToml);
      for (const FrameDetections& f : detections) {
        for (size_t v = 0; v < cameras.size(); ++v) {
          OpenPoseFrame frame;
          frame.layout = KeypointLayout::kBody25;
          for (const Keypoints18& k : f.views[v])
            frame.people.push_back(FromD3pKeypoints(k, KeypointLayout::kBody25));
          char file[96];
          std::snprintf(file, sizeof(file), "%s_%012lld_keypoints.json", names[v].c_str(),
                        static_cast<long long>(f.frame));
          const fs::path dir = fs::path(output) / "pose" / (names[v] + "_json");
          fs::create_directories(dir);
          WriteFileAtomic(dir / file, SerializeOpenPoseJson(frame));
        }
      }
    }
    fs::create_directories(truth_dir);
    if (masks) {
      // Silhouettes by the CPU label renderer, exact through each lens.
      const Session session = Session::Open(output);
      LabelRenderer renderer(nullptr);
      BodyEvaluator evaluator(*model);
      std::string poses_text;
      ProgressReporter progress(command.Progress(), "render masks", int64_t(motion.poses.size()));
      for (size_t f = 0; f < motion.poses.size(); ++f) {
        BodyParameters p = shape;
        p.pose = motion.poses[f];
        evaluator.Evaluate(p);
        for (size_t v = 0; v < cameras.size(); ++v) {
          const cv::Mat mask = renderer.Render(cameras[v], *model, evaluator.vertices()).mask;
          const fs::path path = session.MaskPath(names[v], int64_t(f));
          fs::create_directories(path.parent_path());
          WritePng(path, mask);
        }
        poses_text += SerializePoseFrame({FrameStem(int64_t(f)), motion.poses[f]}) + "\n";
        progress.Advance();
      }
      WriteFileAtomic(truth_dir / "poses.jsonl", poses_text);
      WriteShapeFile(truth_dir / "shape.json", shape);
    }
    WriteJoints3dJsonl(truth_dir / "joints3d.jsonl", TruthFrames(people[0], studio.num_cameras),
                       names);
    // What the noise did, so that a run can be scored.
    nlohmann::json applied;
    int outliers = 0, swaps = 0;
    for (size_t f = 0; f < truth.outliers.size(); ++f) {
      for (size_t v = 0; v < cameras.size(); ++v) {
        outliers += std::popcount(truth.outliers[f][v]);
        swaps += truth.swapped[f][v] != 0;
      }
    }
    applied["seed"] = noise.seed;
    applied["camera_seed"] = studio.seed;
    applied["outliers"] = outliers;
    applied["swapped_view_frames"] = swaps;
    applied["swapped"] = truth.swapped;
    applied["outlier_bits"] = truth.outliers;
    applied["subject_index"] = truth.subject;
    WriteFileAtomic(truth_dir / "noise.json", applied.dump() + "\n");
    command.WriteEffectiveConfigBeside(truth_dir / "noise.json");
    std::cout << "wrote " << frames << " frames of " << cameras.size() << " cameras to " << output
              << " (" << layout << " layout; " << outliers << " outlier keypoints, " << swaps
              << " swapped view-frames; truth in " << truth_dir.string() << ")\n";
  });
}

}  // namespace d3p::cli
