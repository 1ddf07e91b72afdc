#include "groundtruth/pose_sequence.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/error.h"

namespace d3p {
namespace {

constexpr int kRightHip = 8, kLeftHip = 11, kRightShoulder = 2, kLeftShoulder = 5;

}  // namespace

bool PoseSequenceOptions::Check(std::string* why) const {
  if (!solver.Check(why) || !start.Check(why)) return false;
  if (min_start_joints < 3 || min_start_joints > kNumKeypoints) {
    *why = "min_start_joints must lie in [3, 18], got " + std::to_string(min_start_joints);
    return false;
  }
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    *why = "min_confidence must lie in [0, 1], got " + FormatDouble(min_confidence);
    return false;
  }
  return true;
}

PoseFrameInput SubjectInput(const FrameDetections& detections, const FrameJoints& joints,
                            const PoseSequenceOptions& options) {
  PoseFrameInput input;
  input.frame = detections.frame;
  input.keypoints.resize(detections.views.size());
  input.masks.assign(detections.views.size(), nullptr);
  for (size_t v = 0; v < detections.views.size(); ++v) {
    const int person = v < joints.person.size() ? joints.person[v] : -1;
    if (person < 0 || size_t(person) >= detections.views[v].size()) continue;
    // The detection as the triangulation used it: with its left/right swap repaired.
    Keypoints18 subject = detections.views[v][size_t(person)];
    if (v < joints.swapped.size() && joints.swapped[v])
      subject = SwapLeftRight(subject, joints.swapped[v]);
    for (int k = 0; k < kNumKeypoints; ++k) {
      const Keypoint2D& p = subject[size_t(k)];
      if (!(p.confidence > 0 && p.confidence >= options.min_confidence)) continue;
      if (options.accepted_views_only &&
          !(joints.joints[size_t(k)].views_used & (ViewMask(1) << v)))
        continue;
      input.keypoints[v][size_t(k)] = p;
    }
  }
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (joints.joints[size_t(k)].valid()) input.joints[size_t(k)] = joints.joints[size_t(k)].point;
  }
  return input;
}

PoseSequenceSolver::PoseSequenceSolver(const BodyModel& model, const PosePrior* prior,
                                       std::vector<Camera> cameras, const BodyParameters& shape,
                                       const PoseSequenceOptions& options)
    : model_(model),
      prior_(prior),
      cameras_(std::move(cameras)),
      shape_(shape),
      options_(options),
      solver_(model, prior, options.solver),
      evaluator_(model) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "pose sequence options: " << why;
}

bool PoseSequenceSolver::StartFromJoints(
    const std::array<std::optional<Eigen::Vector3d>, kNumKeypoints>& joints,
    BodyParameters* parameters) const {
  const Skeleton& skeleton = Skeleton::Default();
  std::vector<Eigen::Vector3d> targets(size_t(skeleton.num_joints()), Eigen::Vector3d::Zero());
  std::vector<double> weights(size_t(skeleton.num_joints()), 0.0);
  int used = 0;
  for (int k = 0; k < kNumKeypoints; ++k) {
    const KeypointDefinition& d = model_.keypoints[size_t(k)];
    // Keypoints on one skeleton joint are its targets; those on the skin are not.
    if (!joints[size_t(k)] || d.joints.size() != 1 || !d.vertices.empty()) continue;
    targets[size_t(d.joints[0].first)] = *joints[size_t(k)];
    weights[size_t(d.joints[0].first)] = 1;
    ++used;
  }
  if (used < options_.min_start_joints) return false;
  *parameters = shape_;
  PoseVector pose = PoseVector::Zero();
  const auto side = [&](int left, int right) -> std::optional<Eigen::Vector3d> {
    if (joints[size_t(left)] && joints[size_t(right)])
      return *joints[size_t(left)] - *joints[size_t(right)];
    return std::nullopt;
  };
  std::optional<Eigen::Vector3d> left = side(kLeftHip, kRightHip);
  if (!left) left = side(kLeftShoulder, kRightShoulder);
  double yaw = 0;
  if (left && left->head<2>().norm() > 1e-3) yaw = std::atan2(-left->x(), left->y());
  pose.segment<3>(3) = Eigen::Vector3d(0, 0, yaw);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t j = 0; j < targets.size(); ++j) {
    if (weights[j] > 0) centre += targets[j], ++n;
  }
  centre /= n;
  Eigen::Vector3d rest_centre = Eigen::Vector3d::Zero();
  for (size_t j = 0; j < targets.size(); ++j) {
    if (weights[j] > 0) rest_centre += model_.rest.joint_positions[j];
  }
  rest_centre /= n;
  pose.head<3>() = centre - Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * rest_centre;
  SkeletonKinematics kinematics(skeleton, model_.rest);
  FitPoseToJointPositions(&kinematics, targets, weights, shape_.alpha, &pose, options_.start);
  parameters->pose = pose;
  return true;
}

cv::Mat PoseSequenceSolver::RenderMask(const BodyParameters& parameters, size_t v) {
  evaluator_.Evaluate(parameters);
  return renderer_.Render(cameras_[v], model_, evaluator_.vertices()).mask;
}

FrameObservation PoseSequenceSolver::Observation(const PoseFrameInput& input) const {
  D3P_REQUIRE(input.keypoints.size() == cameras_.size() && input.masks.size() == cameras_.size())
      << "frame " << input.frame << ": cues for " << input.keypoints.size() << " views, but "
      << cameras_.size() << " cameras";
  FrameObservation observation;
  for (size_t v = 0; v < cameras_.size(); ++v) {
    ViewObservation view;
    view.camera = cameras_[v];
    view.keypoints = input.keypoints[v];
    view.mask = input.masks[v];
    observation.views.push_back(std::move(view));
  }
  return observation;
}

std::optional<BodyParameters> PoseSequenceSolver::FitShape(
    const std::vector<PoseFrameInput>& inputs, std::vector<size_t>* used,
    PoseSolverSummary* summary) const {
  used->clear();
  *summary = PoseSolverSummary{};
  summary->message = "no frame with masks and joints enough to start";
  std::vector<FrameObservation> frames;
  std::vector<BodyParameters> starts;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const PoseFrameInput& input = inputs[i];
    const bool masked = std::any_of(input.masks.begin(), input.masks.end(),
                                    [](const MaskField* m) { return m != nullptr; });
    BodyParameters p = shape_;
    if (!masked || !StartFromJoints(input.joints, &p)) continue;
    used->push_back(i);
    frames.push_back(Observation(input));
    starts.push_back(p);
  }
  if (frames.empty()) return std::nullopt;
  ShapeOverFramesOptions shape_options;
  shape_options.solver = options_.solver;
  std::vector<size_t> kept;
  *summary = SolveShapeOverFrames(model_, prior_, frames, &starts, shape_options, &kept);
  if (!summary->IsSolutionUsable()) return std::nullopt;
  std::vector<size_t> taken;
  for (size_t k : kept) taken.push_back((*used)[k]);
  *used = taken;
  return starts.front();
}

SolvedPose PoseSequenceSolver::SolveFrame(const PoseFrameInput& input) {
  SolvedPose result;
  result.frame = input.frame;
  const bool follows = previous_ && previous_->solved && previous_->frame == input.frame - 1;
  FrameObservation observation = Observation(input);
  BodyParameters start = shape_;
  if (follows) {
    start.pose = previous_->parameters.pose;
    observation.previous_pose = previous_->parameters.pose;
  } else if (StartFromJoints(input.joints, &start)) {
    result.started = true;
  } else {
    result.message = "no previous frame and too few triangulated joints to start";
    previous_ = result;
    return result;
  }
  result.summary = solver_.Solve(observation, &start);
  result.parameters = start;
  result.solved = result.summary.IsSolutionUsable();
  if (!result.solved) result.message = result.summary.message;
  // Per view: 2D error of the keypoints used, silhouette IoU.
  evaluator_.Evaluate(result.parameters);
  for (size_t v = 0; v < cameras_.size(); ++v) {
    double sum = 0;
    int count = 0;
    for (int k = 0; k < kNumKeypoints; ++k) {
      const Keypoint2D& p = input.keypoints[v][size_t(k)];
      if (p.confidence <= 0) continue;
      sum += (ProjectWorldPoint(cameras_[v], evaluator_.keypoints()[size_t(k)]) -
              Eigen::Vector2d(p.x, p.y))
                 .norm();
      ++count;
    }
    result.error_px.push_back(count ? sum / count : NAN);
    double iou = NAN;
    if (input.masks[v]) {
      const cv::Mat mask = renderer_.Render(cameras_[v], model_, evaluator_.vertices()).mask;
      int both = 0, either = 0;
      for (int y = 0; y < mask.rows; ++y) {
        const unsigned char* m = mask.ptr<unsigned char>(y);
        for (int x = 0; x < mask.cols; ++x) {
          const bool a = m[x] != 0, b = input.masks[v]->Inside({double(x), double(y)});
          both += a && b;
          either += a || b;
        }
      }
      iou = either ? double(both) / either : 1.0;
    }
    result.silhouette_iou.push_back(iou);
  }
  previous_ = result;
  return result;
}

}  // namespace d3p

namespace d3p {

BodyParameters EstimateBoneScalesFromJoints(const BodyModel& model,
                                            const std::vector<FrameJoints>& frames,
                                            std::string* report) {
  // Keypoint pairs whose distance is a bone or a fixed width of the skeleton.
  constexpr std::array<std::array<int, 2>, 12> kBones = {{{2, 3},
                                                          {3, 4},
                                                          {5, 6},
                                                          {6, 7},
                                                          {8, 9},
                                                          {9, 10},
                                                          {11, 12},
                                                          {12, 13},
                                                          {2, 5},
                                                          {8, 11},
                                                          {1, 8},
                                                          {1, 11}}};
  std::vector<double> lengths;
  std::vector<std::array<int, 2>> bones;
  std::ostringstream text;
  text << "bone scales from the median lengths of triangulated bones (frames per bone:";
  for (const auto& [a, b] : kBones) {
    std::vector<double> l;
    for (const FrameJoints& f : frames) {
      const JointEstimate &ja = f.joints[size_t(a)], &jb = f.joints[size_t(b)];
      if (ja.status == JointStatus::kMissing || jb.status == JointStatus::kMissing) continue;
      if (ja.status == JointStatus::kInterpolated || jb.status == JointStatus::kInterpolated)
        continue;
      l.push_back((ja.point - jb.point).norm());
    }
    text << " " << l.size();
    if (l.size() < 3) continue;
    std::nth_element(l.begin(), l.begin() + long(l.size() / 2), l.end());
    lengths.push_back(l[l.size() / 2]);
    bones.push_back({a, b});
  }
  text << "); beta at the mean";
  BodyParameters p;
  if (bones.size() < 4) {
    text.str("");
    text << "too few triangulated bones (" << bones.size() << ") for bone scales: the mean body";
    if (report) *report = text.str();
    return p;
  }
  BodyEvaluator evaluator(model);
  AlphaJacobian ja, jb;
  for (int iteration = 0; iteration < 10; ++iteration) {
    evaluator.EvaluateKeypoints(p);
    Eigen::Matrix<double, kNumBoneScales, kNumBoneScales> h;
    Eigen::Matrix<double, kNumBoneScales, 1> g;
    h.setZero();
    g.setZero();
    for (size_t i = 0; i < bones.size(); ++i) {
      const Eigen::Vector3d d =
          evaluator.keypoints()[size_t(bones[i][0])] - evaluator.keypoints()[size_t(bones[i][1])];
      evaluator.KeypointJacobians(bones[i][0], nullptr, &ja, nullptr);
      evaluator.KeypointJacobians(bones[i][1], nullptr, &jb, nullptr);
      const Eigen::Matrix<double, 1, kNumBoneScales> j = d.normalized().transpose() * (ja - jb);
      const double r = d.norm() - lengths[i];
      h += j.transpose() * j;
      g += j.transpose() * r;
    }
    // A weak pull to the mean: 1 cm of bone length per σ.
    for (int k = 0; k < kNumBoneScales; ++k) {
      const double s = model.alpha[size_t(k)].sigma > 0 ? model.alpha[size_t(k)].sigma : 1;
      const double w = 1e-4 / (s * s);
      h(k, k) += w;
      g[k] += w * p.alpha[k];
    }
    const Eigen::Matrix<double, kNumBoneScales, 1> step = -h.ldlt().solve(g);
    p.alpha += step;
    if (step.norm() < 1e-9) break;
  }
  if (report) *report = text.str();
  return p;
}

}  // namespace d3p
