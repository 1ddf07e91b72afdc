#include "tests/solver/solver_scene.h"

#include <cmath>
#include <filesystem>

#include "body/bvh.h"
#include "body/bvh_retarget.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/shape_prior.h"
#include "simulation/studio.h"
#include "tests/test_support.h"

namespace d3p::test {

std::vector<PoseVector> CmuWalkPoses(const BodyModel& model, int frames, int step) {
  const std::optional<std::filesystem::path> data = DataDir();
  if (!data) return {};
  const std::filesystem::path bvh = *data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh";
  if (!std::filesystem::exists(bvh)) return {};
  const BvhMotion motion = ReadBvh(bvh);
  BvhRetargetOptions options;
  options.first_frame = 40;
  options.frame_step = step;
  options.max_frames = frames;
  RetargetedMotion m =
      RetargetBvh(motion, *JointMapForSkeleton(motion), Skeleton::Default(), model.rest, options);
  // Centre the walk on the court.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const PoseVector& p : m.poses) centre += p.head<2>() / double(m.poses.size());
  for (PoseVector& p : m.poses) p.head<2>() -= centre + model.rest.joint_positions[0].head<2>();
  return m.poses;
}

SolverScene::SolverScene(const BodyModel& model, const std::vector<PoseVector>& poses,
                         unsigned shape_seed, int width, int height)
    : model_(model), poses_(poses), evaluator_(model), other_(model) {
  simulation::StudioOptions studio;
  studio.width = width;
  studio.height = height;
  studio.focal_px = 900.0 * width / 1600;
  cameras_ = simulation::StudioCameras(studio);
  const ShapePrior prior = LoadShapePrior();
  std::mt19937 rng(shape_seed);
  shape_ = ShapeFromStandardised(model, prior.Sample(rng));
  masks_.resize(cameras_.size());
  fields_.resize(cameras_.size());
}

BodyParameters SolverScene::Truth(size_t frame) const {
  BodyParameters p = shape_;
  p.pose = Skeleton::Default().Clamp(poses_[frame]);
  return p;
}

FrameObservation SolverScene::Observe(size_t frame, const CueOptions& options) {
  return ObserveBody(Truth(frame), frame, options);
}

FrameObservation SolverScene::ObserveUnclamped(size_t frame, const CueOptions& options) {
  BodyParameters body = shape_;
  body.pose = poses_[frame];
  return ObserveBody(body, frame, options);
}

FrameObservation SolverScene::ObserveBody(const BodyParameters& truth, size_t frame,
                                          const CueOptions& options) {
  evaluator_.Evaluate(truth);
  std::mt19937 rng(options.seed + 1000 * unsigned(frame));
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<int> views = options.views;
  if (views.empty()) {
    for (size_t v = 0; v < cameras_.size(); ++v) views.push_back(int(v));
  }
  FrameObservation obs;
  for (int v : views) {
    const Camera& camera = cameras_[size_t(v)];
    ViewObservation view;
    view.camera = camera;
    for (int k = 0; k < kNumKeypoints; ++k) {
      Eigen::Vector2d p = ProjectWorldPoint(camera, evaluator_.keypoints()[size_t(k)]);
      p += options.keypoint_sigma_px * Eigen::Vector2d(noise(rng), noise(rng));
      if (unit(rng) < options.outlier_rate) {
        const double angle = 2 * M_PI * unit(rng), r = 50 + 150 * unit(rng);
        p += r * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      }
      view.keypoints[size_t(k)] = {p.x(), p.y(), 1.0};
    }
    LabelRenderOptions render;
    const LabelImages labels = renderer_.Render(camera, model_, evaluator_.vertices(), render);
    masks_[size_t(v)] = labels.mask.clone();
    if (options.masks) {
      fields_[size_t(v)] = MaskField(labels.mask);
      view.mask = &fields_[size_t(v)];
    }
    if (options.orientations) {
      const Eigen::Matrix3d cam_from_world = camera.cam_from_world.RotationMatrix();
      for (int l = 0; l < kNumLimbs; ++l) {
        Eigen::Vector3d d = cam_from_world * evaluator_.limb_directions()[size_t(l)];
        d += options.orientation_sigma_rad * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        view.limb_directions[size_t(l)] = d.normalized();
        view.limb_confidence[size_t(l)] = 1;
      }
    }
    if (options.iuv_samples > 0) {
      std::vector<cv::Point> on_body;
      for (int y = 0; y < labels.chart.rows; ++y) {
        for (int x = 0; x < labels.chart.cols; ++x) {
          if (labels.chart.at<unsigned char>(y, x)) on_body.emplace_back(x, y);
        }
      }
      const size_t step = std::max<size_t>(1, on_body.size() / size_t(options.iuv_samples));
      for (size_t i = step / 2; i < on_body.size(); i += step) {
        const cv::Point q = on_body[i];
        const cv::Vec2f uv = labels.uv.at<cv::Vec2f>(q);
        // 8-bit IUV files round U and V to 1/255.
        view.iuv.push_back(
            {Eigen::Vector2d(q.x, q.y), labels.chart.at<unsigned char>(q),
             Eigen::Vector2d(std::round(uv[0] * 255) / 255, std::round(uv[1] * 255) / 255)});
      }
    }
    obs.views.push_back(std::move(view));
  }
  return obs;
}

double SolverScene::KeypointError(const BodyParameters& a, const BodyParameters& b) {
  evaluator_.EvaluateKeypoints(a);
  other_.EvaluateKeypoints(b);
  double sum = 0;
  for (int k = 0; k < kNumKeypoints; ++k) {
    sum += (evaluator_.keypoints()[size_t(k)] - other_.keypoints()[size_t(k)]).norm();
  }
  return 1000 * sum / kNumKeypoints;
}

double SolverScene::VertexError(const BodyParameters& a, const BodyParameters& b) {
  evaluator_.Evaluate(a);
  other_.Evaluate(b);
  double sum = 0;
  for (int i = 0; i < model_.num_vertices(); ++i) {
    sum += (evaluator_.vertices()[size_t(i)] - other_.vertices()[size_t(i)]).norm();
  }
  return 1000 * sum / model_.num_vertices();
}

std::vector<double> SolverScene::Iou(const BodyParameters& p, const std::vector<int>& views) {
  evaluator_.Evaluate(p);
  std::vector<double> iou;
  for (int v : views) {
    const LabelImages labels =
        renderer_.Render(cameras_[size_t(v)], model_, evaluator_.vertices(), {});
    cv::Mat both, either;
    cv::bitwise_and(labels.mask, masks_[size_t(v)], both);
    cv::bitwise_or(labels.mask, masks_[size_t(v)], either);
    iou.push_back(double(cv::countNonZero(both)) / std::max(1, cv::countNonZero(either)));
  }
  return iou;
}

}  // namespace d3p::test
