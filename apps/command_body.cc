#include <array>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/bvh_retarget.h"
#include "body/model_location.h"
#include "body/skeleton.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image_files.h"
#include "core/logging.h"
#include "iuv_render/body_preview.h"

namespace d3p::cli {

int RunBodySkeleton(int argc, char** argv) {
  Command command("body skeleton", "Print the 45-DOF skeleton: joints, DOFs, motions and limits");
  bool markdown = false;
  command.app().add_flag("--markdown", markdown,
                         "Print a markdown table (as in docs/body_model.md)");
  return command.Run(argc, argv,
                     [&] { std::cout << DescribeSkeleton(Skeleton::Default(), markdown); });
}

namespace {

// The joint map for a BVH file's skeleton, told by its root joint.
BvhJointMap JointMapFor(const BvhMotion& motion, const std::string& path) {
  if (auto map = JointMapForSkeleton(motion)) return *map;
  ThrowInputError(path, "ROOT",
                  "unknown BVH skeleton; d3p maps CMU's cgspeed skeleton (Hips, ...) and "
                  "Reallusion's CC_Base skeleton (CC_Base_Hip, ...)",
                  motion.joints.empty() ? "" : motion.joints[0].name);
}

std::vector<PoseVector> ShowcasePoses(const Skeleton& skeleton) {
  const double deg = std::numbers::pi / 180;
  std::vector<PoseVector> poses = {Skeleton::RestPose(), skeleton.TPose()};
  PoseVector p = PoseVector::Zero();
  p[skeleton.FindDof("left_shoulder_flexion")] = 90 * deg;
  p[skeleton.FindDof("left_elbow_flexion")] = 90 * deg;
  p[skeleton.FindDof("right_hip_flexion")] = 80 * deg;
  p[skeleton.FindDof("right_knee_flexion")] = 100 * deg;
  p[skeleton.FindDof("spine_upper_twist_left")] = 25 * deg;
  poses.push_back(p);
  return poses;
}

}  // namespace

int RunBodyPreview(int argc, char** argv) {
  Command command("body preview",
                  "Render the body model in poses, views and shapes to a PNG contact sheet");
  std::string model_path, bvh, output;
  int frames = 6, first_frame = 1;
  std::vector<double> views = {45};
  std::vector<std::string> sigma_grid, shapes, labels;
  double sigmas = 3;
  BodyPreviewOptions options;
  CLI::App& app = command.app();
  AddModelOption(app, &model_path);
  ShapeOption shape_option;
  shape_option.Add(app, "--shape", ShapeJsonForm() + " (default: mean shape)");
  app.add_option("--bvh", bvh,
                 "BVH clip to retarget (CMU cgspeed or CC_Base skeleton); default: showcase poses");
  app.add_option("--frames", frames, "Number of poses to show, spread over the clip")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--first-frame", first_frame, "First BVH frame (frame 0 is often a T-pose)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option(
         "--views", views,
         "Camera headings in degrees (0 = in front, 90 = from the subject's left), one row each")
      ->capture_default_str();
  app.add_option(
      "--sigma-grid", sigma_grid,
      "Shape grid instead of poses: one row per named alpha/beta parameter at -s, 0, +s sigma");
  app.add_option("--sigmas", sigmas,
                 "s for --sigma-grid (a direction with female and male values shows those)")
      ->capture_default_str();
  app.add_option(
         "--shapes", shapes,
         "Shape grid instead of poses: one column per shape JSON, one row per view, at rest")
      ->excludes("--sigma-grid");
  app.add_option("--labels", labels,
                 "With --shapes: a caption for each shape (default: its file name)");
  std::string pose_set = "showcase";
  app.add_option("--poses", pose_set,
                 "Without --bvh: rest (A-pose), tpose or showcase (rest, T-pose, a step)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rest", "tpose", "showcase"}));
  app.add_flag("--charts", options.chart_colors, "Colour triangles by DensePose chart");
  app.add_option("--tile", options.tile_width, "Tile width in pixels (height is 1.54x)")
      ->capture_default_str()
      ->check(CLI::Range(64, 2048));
  app.add_option("-o,--output", output, "PNG file to write")->required();
  return command.Run(argc, argv, [&] {
    const Skeleton& skeleton = Skeleton::Default();
    const BodyModel model = LoadBodyModel(model_path);
    BodyParameters shape = shape_option.Read(model);
    options.tile_height = static_cast<int>(std::lround(options.tile_width * 1.54));
    options.focal_px = 380.0 * options.tile_width / 260.0;
    std::vector<PreviewFrame> sheet_frames;
    if (!shapes.empty()) {
      if (!labels.empty() && labels.size() != shapes.size())
        ThrowInputError("--labels", std::to_string(labels.size()) + " labels",
                        "give one per --shapes file (" + std::to_string(shapes.size()) + ")");
      for (size_t v = 0; v < views.size(); ++v) {
        for (size_t c = 0; c < shapes.size(); ++c) {
          PreviewFrame f;
          f.parameters = shape_option.ReadFile(model, shapes[c]);
          f.label = labels.empty() ? std::filesystem::path(shapes[c]).stem().string() : labels[c];
          f.row = static_cast<int>(v);
          f.azimuth_deg = views[v];
          sheet_frames.push_back(f);
        }
      }
    } else if (!sigma_grid.empty()) {
      for (size_t r = 0; r < sigma_grid.size(); ++r) {
        const int alpha = model.FindAlpha(sigma_grid[r]);
        const int beta = alpha >= 0 ? -1 : model.FindBeta(sigma_grid[r]);
        if (alpha < 0 && beta < 0)
          ThrowInputError("--sigma-grid", sigma_grid[r],
                          "not an alpha or beta name of model " + model.name);
        const ShapeParameter& p = alpha >= 0 ? model.alpha[alpha] : model.beta[beta];
        for (int column = 0; column < 3; ++column) {
          PreviewFrame f;
          f.parameters = shape;
          char label[96];
          double value = 0;
          if (p.HasSexValues()) {
            value = std::array{p.female, 0.0, p.male}[column];
            std::snprintf(label, sizeof(label), "%s: %s", p.name.c_str(),
                          std::array{"female", "mix", "male"}[column]);
          } else {
            const double s = (column - 1) * sigmas;
            value = s * p.sigma;
            std::snprintf(label, sizeof(label), "%s %+.0f sigma", p.name.c_str(), s);
          }
          (alpha >= 0 ? f.parameters.alpha[alpha] : f.parameters.beta[beta]) += value;
          f.label = label;
          f.row = static_cast<int>(r);
          f.azimuth_deg = views.front();
          sheet_frames.push_back(f);
        }
      }
    } else {
      std::vector<PoseVector> poses;
      if (bvh.empty()) {
        if (pose_set == "rest")
          poses = {Skeleton::RestPose()};
        else if (pose_set == "tpose")
          poses = {skeleton.TPose()};
        else
          poses = ShowcasePoses(skeleton);
      } else {
        const BvhMotion motion = ReadBvh(bvh);
        if (first_frame >= motion.num_frames()) {
          ThrowInputError(bvh, "--first-frame",
                          "beyond the clip's " + std::to_string(motion.num_frames()) + " frames",
                          std::to_string(first_frame));
        }
        BvhRetargetOptions retarget;
        retarget.first_frame = first_frame;
        retarget.frame_step =
            std::max(1, (motion.num_frames() - 1 - first_frame) / std::max(1, frames - 1));
        retarget.max_frames = frames;
        const RetargetedMotion motion_d3p =
            RetargetBvh(motion, JointMapFor(motion, bvh), skeleton, model.rest, retarget);
        poses = motion_d3p.poses;
        double worst = 0;
        for (double e : motion_d3p.rms_error_m) worst = std::max(worst, e);
        D3P_LOG(kInfo) << "retargeted " << poses.size() << " frames of " << bvh
                       << " (worst RMS joint error " << worst * 1000 << " mm)";
      }
      for (size_t v = 0; v < views.size(); ++v) {
        for (const PoseVector& pose : poses) {
          PreviewFrame f;
          f.parameters = shape;
          f.parameters.pose = skeleton.Clamp(pose);
          f.azimuth_deg = views[v];
          f.row = poses.size() == 1 ? 0 : static_cast<int>(v);  // one pose: its views side by side
          sheet_frames.push_back(f);
        }
      }
    }
    auto context = OffscreenContext::Create(options.tile_width, options.tile_height);
    const cv::Mat sheet = RenderBodyContactSheet(context.get(), model, sheet_frames, options);
    WritePng(output, sheet);
    command.WriteEffectiveConfigBeside(output);
    std::cout << "wrote " << sheet_frames.size() << " tiles to " << output << " (" << sheet.cols
              << "x" << sheet.rows << ")\n";
  });
}

int RunBodyRetarget(int argc, char** argv) {
  Command command("body retarget", "Retarget a BVH clip to the 45 DOF and write poses.jsonl");
  std::string model_path, bvh, output;
  BvhRetargetOptions options;
  options.first_frame = 1;
  options.max_frames = -1;
  CLI::App& app = command.app();
  app.add_option("bvh", bvh, "BVH clip (CMU cgspeed or CC_Base skeleton)")->required();
  AddModelOption(app, &model_path, "Body model whose skeleton to fit");
  app.add_option("--first-frame", options.first_frame,
                 "First BVH frame (frame 0 is often a T-pose)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--step", options.frame_step, "Keep every n-th frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-frames", options.max_frames, "At most this many frames (-1: all)")
      ->capture_default_str()
      ->check(CLI::Range(-1, 100000000));
  bool keep_position = false;
  app.add_flag("--keep-position", keep_position,
               "Keep the clip's own floor position (default: centre the motion on the origin)");
  app.add_option("-o,--output", output, "poses.jsonl to write")->required();
  return command.Run(argc, argv, [&] {
    const BodyModel model = LoadBodyModel(model_path);
    const BvhMotion motion = ReadBvh(bvh);
    if (options.first_frame >= motion.num_frames()) {
      ThrowInputError(bvh, "--first-frame",
                      "beyond the clip's " + std::to_string(motion.num_frames()) + " frames",
                      std::to_string(options.first_frame));
    }
    RetargetedMotion retargeted =
        RetargetBvh(motion, JointMapFor(motion, bvh), Skeleton::Default(), model.rest, options);
    if (!keep_position && !retargeted.poses.empty()) {
      // The middle of the root's floor track goes to the origin (the studio court's centre).
      Eigen::Vector2d lo = retargeted.poses[0].head<2>(), hi = lo;
      for (const PoseVector& p : retargeted.poses) {
        lo = lo.cwiseMin(p.head<2>());
        hi = hi.cwiseMax(p.head<2>());
      }
      const Eigen::Vector2d centre = 0.5 * (lo + hi) + model.rest.joint_positions[0].head<2>();
      for (PoseVector& p : retargeted.poses) p.head<2>() -= centre;
    }
    std::string text;
    for (size_t i = 0; i < retargeted.poses.size(); ++i) {
      char id[16];
      std::snprintf(id, sizeof(id), "%06d",
                    options.first_frame + static_cast<int>(i) * options.frame_step);
      text += SerializePoseFrame({id, retargeted.poses[i]}) + "\n";
    }
    WriteFileAtomic(output, text);
    command.WriteEffectiveConfigBeside(output);
    double worst = 0;
    for (double e : retargeted.rms_error_m) worst = std::max(worst, e);
    std::cout << "wrote " << retargeted.poses.size() << " poses to " << output
              << " (worst RMS joint error " << worst * 1000 << " mm)\n";
  });
}

}  // namespace d3p::cli
