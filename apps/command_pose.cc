// d3p pose learn-prior: the part-wise PCA pose prior from CMU clips.
// d3p pose solve: the body solved per frame from 2D joints and masks of calibrated views.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/cli.h"
#include "apps/commands.h"
#include "body/body_files.h"
#include "body/bvh.h"
#include "body/bvh_retarget.h"
#include "body/model_location.h"
#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/folder_lock.h"
#include "core/image_files.h"
#include "core/logging.h"
#include "core/session.h"
#include "groundtruth/joints3d_io.h"
#include "groundtruth/pose_sequence.h"
#include "solver/pose_prior.h"

namespace d3p::cli {
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> BvhFiles(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) ThrowInputError(folder.string(), "", "is not a folder");
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder)) {
    if (e.is_regular_file() && e.path().extension() == ".bvh") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) ThrowInputError(folder.string(), "", "holds no .bvh clips");
  return files;
}

// The mask of a camera at a frame, or an empty image where there is none;
// throws naming the file when it is not the camera's size.
cv::Mat ReadMask(const fs::path& path, const Camera& camera) {
  if (!fs::exists(path)) return {};
  cv::Mat mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (mask.empty()) ThrowInputError(path.string(), "", "is not a readable image");
  if (mask.cols != camera.width || mask.rows != camera.height) {
    ThrowInputError(path.string(), "size",
                    "differs from camera " + camera.name + "'s image (" +
                        std::to_string(camera.width) + "x" + std::to_string(camera.height) + ")",
                    std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  }
  return mask;
}

// One tile per view, cropped to the subject and scaled to `tile_height`:
// the observed mask grey, the solved silhouette's outline green, the
// detections used as red crosses, the solved keypoints as blue dots.
cv::Mat Overlay(const std::vector<Camera>& cameras, const std::vector<cv::Mat>& observed,
                const std::vector<cv::Mat>& solved, const PoseFrameInput& input,
                const std::array<Eigen::Vector3d, kNumKeypoints>& keypoints, int tile_height) {
  std::vector<cv::Mat> tiles;
  for (size_t v = 0; v < cameras.size(); ++v) {
    const Camera& c = cameras[v];
    // The subject's box: masks and keypoints, with a margin.
    cv::Rect box;
    for (const cv::Mat* m : {&observed[v], &solved[v]}) {
      if (m->empty()) continue;
      const cv::Rect r = cv::boundingRect(*m);
      box = box.area() ? (box | r) : r;
    }
    for (int k = 0; k < kNumKeypoints; ++k) {
      if (!IsInFront(c, keypoints[size_t(k)])) continue;
      const Eigen::Vector2d p = ProjectWorldPoint(c, keypoints[size_t(k)]);
      const cv::Rect r(int(p.x()), int(p.y()), 1, 1);
      box = box.area() ? (box | r) : r;
    }
    const int margin = std::max(box.width, box.height) / 8 + 4;
    box =
        cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
        cv::Rect(0, 0, c.width, c.height);
    if (box.area() == 0) box = cv::Rect(0, 0, c.width, c.height);
    const double s = double(tile_height) / box.height;
    const cv::Size size(std::max(1, int(std::lround(box.width * s))), tile_height);
    const auto to_tile = [&](double x, double y) {
      return cv::Point2d((x - box.x) * s, (y - box.y) * s);
    };
    cv::Mat tile(size, CV_8UC3, cv::Scalar(40, 40, 40));
    if (!observed[v].empty()) {
      cv::Mat small, grey;
      cv::resize(observed[v](box), small, size, 0, 0, cv::INTER_AREA);
      cv::cvtColor(small / 2, grey, cv::COLOR_GRAY2BGR);
      tile = cv::max(tile, grey);
    }
    if (!solved[v].empty()) {
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(solved[v](box).clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
      for (auto& contour : contours) {
        for (cv::Point& p : contour) p = cv::Point(int(p.x * s), int(p.y * s));
      }
      cv::drawContours(tile, contours, -1, cv::Scalar(60, 220, 60), 1, cv::LINE_AA);
    }
    for (int k = 0; k < kNumKeypoints; ++k) {
      const Keypoint2D& d = input.keypoints[v][size_t(k)];
      if (d.confidence > 0) {
        cv::drawMarker(tile, to_tile(d.x, d.y), cv::Scalar(60, 60, 255), cv::MARKER_CROSS, 9, 1,
                       cv::LINE_AA);
      }
      if (IsInFront(c, keypoints[size_t(k)])) {
        const Eigen::Vector2d p = ProjectWorldPoint(c, keypoints[size_t(k)]);
        cv::circle(tile, to_tile(p.x(), p.y()), 3, cv::Scalar(255, 160, 40), cv::FILLED,
                   cv::LINE_AA);
      }
    }
    cv::putText(tile, c.name, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  cv::Mat sheet;
  cv::hconcat(tiles, sheet);
  return sheet;
}

}  // namespace

int RunPoseLearnPrior(int argc, char** argv) {
  Command command("pose learn-prior",
                  "Learn the part-wise PCA pose prior from motion-capture clips");
  std::string clips, model_path, output;
  int step = 4;
  PosePriorLearnOptions options;
  CLI::App& app = command.app();
  app.add_option("--clips", clips,
                 "Folder of BVH clips, searched recursively (default: the shared data's "
                 "cmu_mocap/)");
  AddModelOption(app, &model_path, "Body model whose skeleton the clips are retargeted to");
  app.add_option("--step", step, "Use every n-th frame of each clip")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--explained-variance", options.explained_variance,
                 "Per part, the fewest modes holding this share of the variance")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  app.add_option("-o,--output", output, "pose_prior.json to write")->required();
  return command.Run(argc, argv, [&] {
    if (clips.empty()) clips = (ConfiguredDataDir() / "cmu_mocap").string();
    const BodyModel model = LoadBodyModel(model_path);
    const std::vector<fs::path> files = BvhFiles(clips);
    std::vector<PoseVector> poses;
    std::vector<std::string> used;
    ProgressReporter progress(command.Progress(), "retarget clips", int64_t(files.size()));
    for (const fs::path& file : files) {
      const BvhMotion motion = ReadBvh(file);
      const std::optional<BvhJointMap> map = JointMapForSkeleton(motion);
      progress.Advance();
      if (!map) {
        D3P_LOG(kWarning) << file.string() << ": unknown BVH skeleton, skipped";
        continue;
      }
      BvhRetargetOptions retarget;
      retarget.first_frame = std::min(1, motion.num_frames() - 1);  // frame 0 is often a T-pose
      retarget.frame_step = step;
      const RetargetedMotion m =
          RetargetBvh(motion, *map, Skeleton::Default(), model.rest, retarget);
      for (const PoseVector& p : m.poses) poses.push_back(Skeleton::Default().Clamp(p));
      used.push_back(file.filename().string() + " (" + std::to_string(m.poses.size()) + ")");
    }
    progress.Finish();
    std::string provenance = "d3p pose learn-prior: " + std::to_string(poses.size()) +
                             " poses (every " + std::to_string(step) + "th frame, mirrored) of " +
                             std::to_string(used.size()) + " clips in " +
                             fs::path(clips).filename().string() + ": ";
    for (size_t i = 0; i < used.size(); ++i) provenance += (i ? ", " : "") + used[i];
    provenance +=
        "; modes per part for " + FormatDouble(options.explained_variance) + " of the variance";
    const PosePrior prior = LearnPosePrior(Skeleton::Default(), poses, options, provenance);
    fs::create_directories(fs::absolute(output).parent_path());
    WritePosePrior(output, prior, Skeleton::Default());
    command.WriteEffectiveConfigBeside(output);
    std::cout << "learnt from " << poses.size() << " poses of " << used.size() << " clips:\n";
    for (const PosePriorPart& p : prior.parts) {
      std::cout << "  " << p.name << ": " << p.basis.cols() << " of " << p.dofs.size()
                << " modes hold " << std::lround(100 * p.explained_variance)
                << "% of the variance\n";
    }
    std::cout << "wrote " << output << "\n";
  });
}

int RunPoseSolve(int argc, char** argv) {
  Command command("pose solve",
                  "Solve the body's pose per frame from 2D joints and masks of calibrated views");
  std::string cameras_path, keypoints_dir, masks_dir, joints_path, prior_path, output, session_dir,
      model_path, truth_path, truth_shape_path, keypoint_layout, loss = "cauchy";
  KeypointFolderOptions folder;
  ShapeOption shape_option;
  PoseSequenceOptions options;
  EnergyWeights& w = options.solver.energy.weights;
  int overlay_every = 25, max_frames = -1, shape_frames = 5;
  bool all_views = false, reverse = false, no_prior = false;
  CLI::App& app = command.app();
  app.add_option("--session", session_dir,
                 "Session folder: calib/, keypoints2d/, masks/, groundtruth/joints3d.jsonl and "
                 "subject/shape.json in; groundtruth/poses.jsonl and reports/poses/ out");
  app.add_option("--cameras", cameras_path,
                 "Calibration: d3p JSON, mrcal, COLMAP, OpenCV or Pose2Sim TOML");
  app.add_option("--keypoints", keypoints_dir,
                 "Folder with one entry per camera: OpenPose JSON folders or COCO JSON files");
  app.add_option("--layout", folder.layout, "Glob for the camera entries of the keypoint folder")
      ->capture_default_str();
  app.add_option(
      "--keypoint-layout", keypoint_layout,
      "coco18 | body25 | body25b | halpe26 (default: as the files name it, else from the "
      "keypoint count; 25 keypoints from their geometry)");
  app.add_option("--masks", masks_dir, "Masks: <dir>/<camera>/<frame>.png (none: no mask term)");
  app.add_option("--joints3d", joints_path,
                 "Triangulated joints (d3p triangulate): which views each joint may use, and "
                 "the start (default: triangulated here)");
  shape_option.Add(
      app, "--shape",
      "The subject's shape (d3p shape fit); default: bone scales from the take's "
      "triangulated bones, then, with masks, the shape fitted to --shape-frames frames");
  AddModelOption(app, &model_path, "Body model");
  app.add_option("--prior", prior_path, "Pose prior (default: the installed pose_prior.json)");
  app.add_flag("--no-prior", no_prior, "Solve without the pose prior");
  app.add_option("-o,--output", output, "Output folder: poses.jsonl, pose_report.txt, overlays/");
  app.add_option("--weight-2d", w.keypoints_2d, "w_2d")->capture_default_str();
  app.add_option("--weight-mask", w.mask, "w_mask")->capture_default_str();
  app.add_option("--weight-mask-reverse", w.mask_reverse, "Weight of the reverse mask term")
      ->capture_default_str();
  app.add_option("--weight-pose-prior", w.pose_prior, "w_pose_prior")->capture_default_str();
  app.add_option("--weight-limits", w.limits, "w_limit")->capture_default_str();
  app.add_option("--weight-temporal", w.temporal, "w_temporal")->capture_default_str();
  app.add_option("--weight-data", w.data, "w_data (multiplies the data terms)")
      ->capture_default_str();
  app.add_option("--weight-prior", w.prior, "w_prior (multiplies the prior terms)")
      ->capture_default_str();
  app.add_option("--loss", loss, "Robust loss of the 2D term")
      ->capture_default_str()
      ->check(CLI::IsMember({"trivial", "huber", "cauchy"}));
  app.add_option("--loss-scale", options.solver.energy.keypoint_loss.scale,
                 "Its scale, in focal lengths (0.01: 10 px at f = 1000 px)")
      ->capture_default_str();
  app.add_option("--mask-voxel", options.solver.energy.mask.voxel_m,
                 "Spacing of the mask term's vertex subsample (m)")
      ->capture_default_str();
  app.add_flag("--reverse-mask", reverse,
               "Also the reverse mask term: silhouette the model does not reach pulls it out "
               "(for a start far off; it biases a body already right outward by a few pixels)");
  app.add_flag("--all-views", all_views,
               "Every view's detection of a joint, not only those the cross-validation accepted");
  app.add_option("--max-iterations", options.solver.max_iterations, "Per frame")
      ->capture_default_str();
  app.add_option("--shape-frames", shape_frames,
                 "Without --shape: fit the shape to the masks of this many frames spread over the "
                 "take (0: bone scales only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 50));
  app.add_option("--max-frames", max_frames, "Solve at most this many frames (-1: all)")
      ->capture_default_str();
  app.add_option("--overlay-every", overlay_every, "An overlay PNG every n-th frame (0: none)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--truth", truth_path, "True poses (poses.jsonl): print the error against them");
  app.add_option("--truth-shape", truth_shape_path, "The true shape for --truth");
  return command.Run(argc, argv, [&] {
    const bool from_session = !session_dir.empty();
    if (from_session == !(cameras_path.empty() && keypoints_dir.empty()))
      throw CLI::ValidationError("give --session, or --cameras, --keypoints and -o");
    if (!from_session && (cameras_path.empty() || keypoints_dir.empty() || output.empty()))
      throw CLI::ValidationError("--cameras, --keypoints and -o are needed together");
    if (!keypoint_layout.empty()) {
      folder.keypoint_layout = ParseKeypointLayout(keypoint_layout);
      if (!folder.keypoint_layout)
        throw CLI::ValidationError("--keypoint-layout: unknown layout '" + keypoint_layout + "'");
    }
    options.solver.energy.keypoint_loss.loss = *kRobustLossNames.Parse(loss);
    options.solver.energy.mask.reverse = reverse;
    options.accepted_views_only = !all_views;
    std::string why;
    if (!options.Check(&why)) throw CLI::ValidationError(why);

    std::optional<Session> session;
    std::vector<Camera> cameras;
    fs::path out_dir, poses_path, reports_dir;
    if (from_session) {
      session = Session::Open(session_dir);
      cameras = SessionCameras(*session);
      keypoints_dir = (session->root() / "keypoints2d").string();
      if (masks_dir.empty() && fs::is_directory(session->root() / "masks"))
        masks_dir = (session->root() / "masks").string();
      if (joints_path.empty() && fs::exists(session->Joints3dPath()))
        joints_path = session->Joints3dPath().string();
      if (shape_option.path.empty() && fs::exists(session->ShapePath()))
        shape_option.path = session->ShapePath().string();
      poses_path = session->PosesPath();
      reports_dir = session->ReportsDir() / "poses";
    } else {
      cameras = ReadCameras(cameras_path);
      out_dir = output;
      poses_path = out_dir / "poses.jsonl";
      reports_dir = out_dir;
    }
    const std::string cameras_source = from_session ? session_dir : cameras_path;
    CheckCameraNames(cameras, cameras_source, CameraNameUse::kMatch);
    const BodyModel model = LoadBodyModel(model_path);
    std::optional<PosePrior> prior;
    if (!no_prior) {
      const fs::path p = prior_path.empty() ? DefaultPosePriorPath() : fs::path(prior_path);
      if (fs::exists(p)) {
        prior = ReadPosePrior(p, Skeleton::Default());
      } else if (!prior_path.empty()) {
        ThrowInputError(prior_path, "", "does not exist");
      } else {
        D3P_LOG(kWarning) << "no pose prior at " << p.string() << ": solving without one";
      }
    }
    if (!masks_dir.empty()) {
      if (!fs::is_directory(masks_dir)) ThrowInputError(masks_dir, "--masks", "is not a folder");
      for (const fs::directory_entry& e : fs::directory_iterator(masks_dir)) {
        if (!e.is_directory()) continue;
        const std::string name = e.path().filename().string();
        if (std::none_of(cameras.begin(), cameras.end(),
                         [&](const Camera& c) { return c.name == name; }))
          ThrowInputError(
              e.path().string(), "camera",
              "masks of a camera the calibration (" + cameras_source + ") does not have", name);
      }
    }
    KeypointFolderReport read;
    const std::vector<FrameDetections> detections =
        ReadKeypointFolder(keypoints_dir, cameras, folder, nullptr, &read);
    D3P_LOG(kInfo) << read.Describe();
    if (detections.empty()) ThrowInputError(keypoints_dir, "keypoints", "holds no frames");
    std::vector<std::string> names;
    for (const Camera& c : cameras) names.push_back(c.name);
    std::vector<FrameJoints> joints;
    if (!joints_path.empty()) {
      joints = ReadJoints3dJsonl(joints_path, names);
    } else {
      D3P_LOG(kInfo) << "triangulating the 2D joints (no --joints3d given)";
      joints = TriangulateSequence(cameras, detections, Joints3dOptions{}, command.Progress());
    }
    std::map<int64_t, const FrameJoints*> joints_by_frame;
    for (const FrameJoints& f : joints) joints_by_frame[f.frame] = &f;
    std::string shape_report;
    BodyParameters shape;
    if (!shape_option.path.empty()) {
      shape = shape_option.Read(model);
      shape_report = "shape from " + shape_option.path + " (fixed)";
    } else {
      shape = EstimateBoneScalesFromJoints(model, joints, &shape_report);
    }
    // A frame's cues: the subject's accepted detections and its masks (held by the caller's
    // vectors).
    const auto load_frame = [&](size_t i, std::vector<cv::Mat>* masks,
                                std::vector<MaskField>* fields) {
      const FrameDetections& d = detections[i];
      const auto jt = joints_by_frame.find(d.frame);
      FrameJoints none;
      none.frame = d.frame;
      none.person.assign(cameras.size(), -1);
      PoseFrameInput input =
          SubjectInput(d, jt == joints_by_frame.end() ? none : *jt->second, options);
      masks->assign(cameras.size(), cv::Mat());
      fields->assign(cameras.size(), MaskField());
      for (size_t v = 0; v < cameras.size() && !masks_dir.empty(); ++v) {
        (*masks)[v] =
            ReadMask(fs::path(masks_dir) / names[v] / (FrameStem(d.frame) + ".png"), cameras[v]);
        if ((*masks)[v].empty()) continue;
        (*fields)[v] = MaskField((*masks)[v]);
        input.masks[v] = &(*fields)[v];
      }
      return input;
    };
    if (shape_option.path.empty() && !masks_dir.empty() && shape_frames > 0) {
      // α refined and β fitted to the silhouettes of a few frames spread evenly over the take.
      const size_t count = std::min(size_t(shape_frames), detections.size());
      std::vector<std::vector<cv::Mat>> masks(count);
      std::vector<std::vector<MaskField>> fields(count);
      std::vector<PoseFrameInput> inputs;
      std::vector<size_t> picked;
      for (size_t k = 0; k < count; ++k) {
        picked.push_back(size_t((double(k) + 0.5) * double(detections.size()) / double(count)));
        inputs.push_back(load_frame(picked.back(), &masks[k], &fields[k]));
      }
      const PoseSequenceSolver starter(model, prior ? &*prior : nullptr, cameras, shape, options);
      std::vector<size_t> used;
      PoseSolverSummary fit;
      const std::optional<BodyParameters> fitted = starter.FitShape(inputs, &used, &fit);
      D3P_LOG(kInfo) << "shape fit: " << fit.BriefReport();
      if (fitted) {
        shape.alpha = fitted->alpha;
        shape.beta = fitted->beta;
        std::string stems;
        for (size_t k : used)
          stems += (stems.empty() ? "" : ", ") + FrameStem(detections[picked[k]].frame);
        shape_report +=
            "; then alpha and beta fitted to the masks of " +
            (used.size() == 1 ? "frame " + stems
                              : std::to_string(used.size()) + " of " + std::to_string(count) +
                                    " frames spread over the take (" + stems + ")") +
            " (poses and shape solved together)";
      } else {
        shape_report += "; the shape fit to the masks failed (" + fit.message + "), mean beta kept";
      }
    }
    D3P_LOG(kInfo) << shape_report;

    const FolderLock lock(from_session ? fs::path(session_dir) : out_dir, "d3p pose solve");
    fs::create_directories(poses_path.parent_path());
    fs::create_directories(reports_dir / "overlays");
    if (shape_option.path.empty())
      WriteShapeFile(poses_path.parent_path() / "shape_estimate.json", shape,
                     {{"how", shape_report}});
    PoseSequenceSolver solver(model, prior ? &*prior : nullptr, cameras, shape, options);
    std::optional<std::vector<PoseFrame>> truth;
    BodyParameters truth_shape = shape;
    if (!truth_path.empty()) truth = ReadPosesJsonl(truth_path);
    if (!truth_shape_path.empty()) truth_shape = shape_option.ReadFile(model, truth_shape_path);
    std::map<std::string, PoseVector> truth_by_frame;
    if (truth) {
      for (const PoseFrame& f : *truth) truth_by_frame[f.frame] = f.pose;
    }
    BodyEvaluator solved_body(model), true_body(model);
    std::vector<double> joint_errors, vertex_errors, ious, errors_px, times;
    int unsolved = 0, solved_count = 0;
    std::string text;
    const size_t count =
        max_frames < 0 ? detections.size() : std::min(detections.size(), size_t(max_frames));
    ProgressReporter progress(command.Progress(), "solve poses", int64_t(count));
    for (size_t i = 0; i < count; ++i) {
      const FrameDetections& d = detections[i];
      std::vector<cv::Mat> masks;
      std::vector<MaskField> fields;
      const PoseFrameInput input = load_frame(i, &masks, &fields);
      const SolvedPose r = solver.SolveFrame(input);
      progress.Advance();
      if (!r.solved) {
        ++unsolved;
        D3P_LOG(kInfo) << "frame " << d.frame << ": " << r.message;
        continue;
      }
      ++solved_count;
      times.push_back(r.summary.seconds);
      nlohmann::json line = {
          {"frame", FrameStem(d.frame)},
          {"pose",
           std::vector<double>(r.parameters.pose.data(), r.parameters.pose.data() + kNumPoseDofs)},
          {"shape", shape_option.path.empty() ? "shape_estimate.json" : shape_option.path},
          {"termination", TerminationName(r.summary.termination)},
          {"iterations", r.summary.iterations},
          {"started_from_joints", r.started}};
      nlohmann::json cost = {{"total", r.summary.final_cost}};
      for (int t = 0; t < kNumEnergyTerms; ++t)
        cost[std::string(EnergyTermName(EnergyTerm(t)))] = r.summary.final_costs[size_t(t)];
      line["cost"] = cost;
      nlohmann::json views = nlohmann::json::array();
      for (size_t v = 0; v < cameras.size(); ++v) {
        nlohmann::json view = {{"camera", names[v]}};
        view["error_px"] =
            std::isfinite(r.error_px[v]) ? nlohmann::json(r.error_px[v]) : nlohmann::json();
        view["iou"] = std::isfinite(r.silhouette_iou[v]) ? nlohmann::json(r.silhouette_iou[v])
                                                         : nlohmann::json();
        if (std::isfinite(r.silhouette_iou[v])) ious.push_back(r.silhouette_iou[v]);
        if (std::isfinite(r.error_px[v])) errors_px.push_back(r.error_px[v]);
        views.push_back(view);
      }
      line["views"] = views;
      text += line.dump() + "\n";
      const auto t = truth_by_frame.find(FrameStem(d.frame));
      if (t != truth_by_frame.end()) {
        BodyParameters a = r.parameters, b = truth_shape;
        b.pose = t->second;
        solved_body.Evaluate(a);
        true_body.Evaluate(b);
        double je = 0, ve = 0;
        for (int k = 0; k < kNumKeypoints; ++k)
          je += (solved_body.keypoints()[size_t(k)] - true_body.keypoints()[size_t(k)]).norm();
        for (int v = 0; v < model.num_vertices(); ++v)
          ve += (solved_body.vertices()[size_t(v)] - true_body.vertices()[size_t(v)]).norm();
        joint_errors.push_back(1000 * je / kNumKeypoints);
        vertex_errors.push_back(1000 * ve / model.num_vertices());
      }
      if (overlay_every > 0 && (solved_count - 1) % overlay_every == 0) {
        std::vector<cv::Mat> silhouettes;
        for (size_t v = 0; v < cameras.size(); ++v)
          silhouettes.push_back(solver.RenderMask(r.parameters, v));
        solved_body.EvaluateKeypoints(r.parameters);
        WritePng(reports_dir / "overlays" / (FrameStem(d.frame) + ".png"),
                 Overlay(cameras, masks, silhouettes, input, solved_body.keypoints(), 420));
      }
    }
    progress.Finish();
    WriteFileAtomic(poses_path, text);
    const auto mean = [](const std::vector<double>& x) {
      double s = 0;
      for (double v : x) s += v;
      return x.empty() ? NAN : s / double(x.size());
    };
    std::ostringstream report;
    report << solved_count << " of " << count << " frames solved (" << unsolved
           << " without a start); " << shape_report << "\n"
           << "mask term: " << solver.solver().energy().mask_vertices().size() << " of "
           << model.num_vertices() << " vertices" << (masks_dir.empty() ? " (no masks given)" : "")
           << "\n"
           << "mean 2D error of the keypoints used " << mean(errors_px) << " px";
    if (!ious.empty()) {
      report << ", silhouette IoU mean " << mean(ious) << " (lowest "
             << *std::min_element(ious.begin(), ious.end()) << ")";
    }
    report << "; " << mean(times) * 1e3 << " ms per frame\n";
    if (!joint_errors.empty()) {
      report << "against the truth (" << joint_errors.size() << " frames): mean keypoint error "
             << mean(joint_errors) << " mm, mean vertex error " << mean(vertex_errors) << " mm\n";
    }
    WriteFileAtomic(reports_dir / "pose_report.txt", report.str());
    command.WriteEffectiveConfigBeside(poses_path);
    if (session)
      session->RecordCommand({command.name(), std::vector<std::string>(argv + 1, argv + argc),
                              command.EffectiveConfig(), "", ""});
    std::cout << report.str() << "wrote " << poses_path.string() << " and "
              << (reports_dir / "pose_report.txt").string() << " (overlays in "
              << (reports_dir / "overlays").string() << ")\n";
  });
}

}  // namespace d3p::cli
