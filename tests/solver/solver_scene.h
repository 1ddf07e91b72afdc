#pragma once

// A synthetic studio frame with known answers for the solver's tests: the
// default body in a CMU pose with an ANSUR-like shape (a draw of the learned
// shape prior), seen by the studio's cameras; its cues made from the truth
// (keypoints with noise, masks, limb directions and IUV pixels rendered by
// the CPU label renderer).

#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "iuv_render/label_renderer.h"
#include "solver/observations.h"

namespace d3p::test {

struct CueOptions {
  double keypoint_sigma_px = 0;
  double outlier_rate = 0;  // keypoints moved 50-200 px
  bool masks = true;
  bool orientations = false;
  double orientation_sigma_rad = 0;
  int iuv_samples = 0;     // per view, from the rendered IUV image
  std::vector<int> views;  // empty: all
  unsigned seed = 3;
};

class SolverScene {
 public:
  // `poses` from a CMU clip (RetargetBvh of 02_01); `shape_seed` draws the shape.
  SolverScene(const BodyModel& model, const std::vector<PoseVector>& poses, unsigned shape_seed,
              int width = 800, int height = 600);

  const BodyModel& model() const { return model_; }
  const std::vector<Camera>& cameras() const { return cameras_; }
  const std::vector<PoseVector>& poses() const { return poses_; }
  const BodyParameters& shape() const { return shape_; }  // pose unused
  BodyParameters Truth(size_t frame) const;

  // Cues of frame `frame`; masks are held by the scene (valid while it lives).
  FrameObservation Observe(size_t frame, const CueOptions& options);
  // The same for the pose as given, joint angles beyond their limits kept.
  FrameObservation ObserveUnclamped(size_t frame, const CueOptions& options);
  // The true mask of a view at the last Observe() of that frame.
  const cv::Mat& mask(size_t view) const { return masks_[view]; }

  // Mean distance of keypoints (mm) and vertices (mm) between two bodies.
  double KeypointError(const BodyParameters& a, const BodyParameters& b);
  double VertexError(const BodyParameters& a, const BodyParameters& b);
  // Silhouette IoU of `p` against the frame's true mask in each view.
  std::vector<double> Iou(const BodyParameters& p, const std::vector<int>& views);

 private:
  FrameObservation ObserveBody(const BodyParameters& truth, size_t frame,
                               const CueOptions& options);
  const BodyModel& model_;
  std::vector<Camera> cameras_;
  std::vector<PoseVector> poses_;
  BodyParameters shape_;
  BodyEvaluator evaluator_, other_;
  LabelRenderer renderer_{nullptr};
  std::vector<cv::Mat> masks_;
  std::vector<MaskField> fields_;
};

// Poses of CMU 02_01 (walk) retargeted to the model, every `step`-th frame; empty when the
// shared clip is absent.
std::vector<PoseVector> CmuWalkPoses(const BodyModel& model, int frames, int step);

}  // namespace d3p::test
