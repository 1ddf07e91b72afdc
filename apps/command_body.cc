#include <cstdlib>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/bvh_retarget.h"
#include "body/makehuman_import.h"
#include "body/rest_pose.h"
#include "body/skeleton.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"
#include "iuv_render/body_preview.h"

namespace d3p::cli {

int RunBodySkeleton(int argc, char** argv) {
  Command command("body skeleton", "Print the 45-DOF skeleton: joints, DOFs, motions and limits");
  bool markdown = false;
  command.app().add_flag("--markdown", markdown, "Print a markdown table (as in docs/body_model.md)");
  return command.Run(argc, argv, [&] { std::cout << DescribeSkeleton(Skeleton::Default(), markdown); });
}

namespace {

// The joint map for a BVH file's skeleton, told by its root joint.
BvhJointMap JointMapFor(const BvhMotion& motion, const std::string& path) {
  if (motion.FindJoint("Hips") >= 0) return CmuCgspeedJointMap();
  if (motion.FindJoint("CC_Base_Hip") >= 0) return CcBaseJointMap();
  ThrowInputError(path, "ROOT", "unknown BVH skeleton; d3p maps CMU's cgspeed skeleton (Hips, ...) and "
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
                  "Render the MakeHuman-based body in poses (mocap from a BVH file, or showcase poses) to a PNG");
  std::string makehuman, bvh, output;
  int frames = 6, first_frame = 1;
  BodyPreviewOptions options;
  CLI::App& app = command.app();
  if (const char* data = std::getenv("D3P_DATA_DIR")) makehuman = std::string(data) + "/makehuman";
  app.add_option("--makehuman", makehuman, "MakeHuman assets folder (default: $D3P_DATA_DIR/makehuman)")
      ->capture_default_str();
  app.add_option("--bvh", bvh, "BVH clip to retarget (CMU cgspeed or CC_Base skeleton)");
  app.add_option("--frames", frames, "Number of poses to show, spread over the clip")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--first-frame", first_frame, "First BVH frame (frame 0 is often a T-pose)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--azimuth", options.azimuth_deg, "Camera heading in degrees, 0 = in front")->capture_default_str();
  app.add_option("-o,--output", output, "PNG file to write")->required();
  return command.Run(argc, argv, [&] {
    if (makehuman.empty()) throw Error("--makehuman: no folder given and D3P_DATA_DIR is not set");
    const Skeleton& skeleton = Skeleton::Default();
    const ImportedBody imported = ImportMakeHumanBody(makehuman, skeleton);
    // MakeHuman's own rest turned into d3p's measurement A-pose.
    const RebasedBody body = RebaseRestPose(skeleton, imported.rest, imported.mesh, MeasurementAPoseDirections());
    std::vector<PoseVector> poses;
    if (bvh.empty()) {
      poses = ShowcasePoses(skeleton);
    } else {
      const BvhMotion motion = ReadBvh(bvh);
      if (first_frame >= motion.num_frames()) {
        ThrowInputError(bvh, "--first-frame", "beyond the clip's " + std::to_string(motion.num_frames()) + " frames",
                        std::to_string(first_frame));
      }
      BvhRetargetOptions retarget;
      retarget.first_frame = first_frame;
      retarget.frame_step = std::max(1, (motion.num_frames() - 1 - first_frame) / std::max(1, frames - 1));
      retarget.max_frames = frames;
      const RetargetedMotion motion_d3p = RetargetBvh(motion, JointMapFor(motion, bvh), skeleton, body.rest, retarget);
      poses = motion_d3p.poses;
      double worst = 0;
      for (double e : motion_d3p.rms_error_m) worst = std::max(worst, e);
      D3P_LOG(kInfo) << "retargeted " << poses.size() << " frames of " << bvh << " (worst RMS joint error "
                     << worst * 1000 << " mm)";
    }
    auto context = OffscreenContext::Create(options.tile_width, options.tile_height);
    const cv::Mat sheet = RenderBodyContactSheet(context.get(), {&skeleton, &body.rest, &body.mesh, &imported.triangles},
                                                 poses, options);
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", sheet, png)) throw Error(output + ": PNG encoding failed");
    WriteFileAtomic(output, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    command.WriteEffectiveConfigBeside(output);
    std::cout << "wrote " << poses.size() << " poses to " << output << " (" << sheet.cols << "x" << sheet.rows << ")\n";
  });
}

}  // namespace d3p::cli
