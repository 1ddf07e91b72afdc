#pragma once

// What the pose solver fits a body to, for one frame: per view, a calibrated
// camera and any of the cues below. A cue that is absent (confidence 0, no
// mask, no IUV samples) adds nothing. Pixels follow docs/conventions.md.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/keypoints.h"
#include "solver/mask_field.h"

namespace d3p {

// A pixel of an IUV image with a reliable part label: the model's surface
// point of that (chart, u, v) must project onto the pixel.
struct IuvSample {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  int chart = 0;  // 1..24
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
};

struct ViewObservation {
  Camera camera;
  // The 18 keypoints (COCO-18) in pixels; confidence weighs the term, 0 leaves a keypoint out.
  std::array<Keypoint2D, kNumKeypoints> keypoints{};
  // The observed silhouette; not owned, must outlive the solve; null: no mask term.
  const MaskField* mask = nullptr;
  // Part orientations: the unit direction of each limb (LimbKeypoints) in
  // this camera's frame, with a confidence (0: not observed).
  std::array<Eigen::Vector3d, kNumLimbs> limb_directions{};
  std::array<double, kNumLimbs> limb_confidence{};
  std::vector<IuvSample> iuv;
};

struct FrameObservation {
  std::vector<ViewObservation> views;
  std::optional<PoseVector> previous_pose;  // the solved previous frame, for E_temporal
};

}  // namespace d3p
