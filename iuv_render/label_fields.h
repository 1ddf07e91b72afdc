#pragma once

// Label fields computed from rendered labels and the posed body
// (docs/labels.md): part-orientation fields (POF) for the 17 limbs, keypoint
// heatmaps, and keypoint visibility from the depth buffer.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>

#include "body/body_evaluator.h"
#include "iuv_render/label_renderer.h"

namespace d3p {

// Which pixels carry a limb's direction.
enum class PofRegion {
  // By chart: arm and leg limbs own their two charts (front and back); the
  // torso charts go to the nearest of the four torso limbs (neck to each
  // shoulder and hip) and the head charts to the nearest of the five head
  // limbs, nearest measured in 3D from the pixel's surface point.
  kCharts,
  // By distance: the nearest limb whose 3D segment lies within its radius of
  // the pixel's surface point (Total Capture's rule, in 3D).
  kRadius,
};

struct PofOptions {
  PofRegion region = PofRegion::kCharts;
  // kRadius: radius per limb (metres), in LimbKeypoints() order (docs/body_model.md).
  std::array<double, kNumLimbs> radius_m = {0.12, 0.07, 0.06, 0.12, 0.07, 0.06, 0.15, 0.10, 0.08,
                                            0.15, 0.10, 0.08, 0.07, 0.04, 0.04, 0.04, 0.04};
  bool Check(std::string* why) const;
};

// Per pixel: the index of its limb (0..16), −1 where none.
cv::Mat PofLimbIndex(const LabelImages& labels, const BodyModel& model,
                     const std::vector<Eigen::Vector3d>& vertices,
                     const std::array<Eigen::Vector3d, kNumKeypoints>& keypoints_world,
                     const PofOptions& options = {});
// The limbs' unit directions in camera coordinates.
std::array<Eigen::Vector3f, kNumLimbs> LimbDirectionsInCamera(
    const Camera& camera, const std::array<Eigen::Vector3d, kNumLimbs>& directions_world);
// The 51-channel field (CV_32FC(51)): channels 3l..3l+2 hold limb l's unit
// direction in camera coordinates on its pixels, zero elsewhere. `field` is
// reused when it already has the size (big buffers: page faults cost more
// than the work on a virtual machine).
void PofField(const cv::Mat& limb_index, const Camera& camera,
              const std::array<Eigen::Vector3d, kNumLimbs>& directions_world, cv::Mat* field);
// Row y of that field into `row` (width × 51 values, zeroed by the caller);
// T is float or cv::float16_t. The writer streams the field this way.
template <typename T>
void PofFieldRow(const cv::Mat& limb_index, int y,
                 const std::array<Eigen::Vector3f, kNumLimbs>& directions_cam, T* row);

struct KeypointLabels {
  std::array<Eigen::Vector2d, kNumKeypoints>
      pixel;                                  // through the camera model (distortion included)
  std::array<double, kNumKeypoints> depth_m;  // camera z
  std::array<bool, kNumKeypoints> in_image;
  std::array<bool, kNumKeypoints> visible;  // in the image and not hidden by the body
};

struct VisibilityOptions {
  // A keypoint is hidden when the body's front surface at its pixel lies more
  // than this in front of it: joints sit inside limbs, face points on the skin.
  double joint_tolerance_m = 0.10;
  double surface_tolerance_m = 0.02;
};

KeypointLabels LabelKeypoints(const Camera& camera, const LabelImages& labels,
                              const BodyModel& model,
                              const std::array<Eigen::Vector3d, kNumKeypoints>& keypoints_world,
                              const VisibilityOptions& options = {});

// 18 Gaussian confidence maps (CV_32FC(18)), exp(−d²/2σ²) around each
// keypoint's pixel, for keypoints in front of the camera (CPM-style).
// `maps` is reused when it already has the size.
void KeypointHeatmaps(const KeypointLabels& keypoints, int width, int height, double sigma_px,
                      cv::Mat* maps);
// Row y of those maps into `row` (width × 18 values, zeroed by the caller);
// T is float or cv::float16_t.
template <typename T>
void HeatmapRow(const KeypointLabels& keypoints, int width, int y, double sigma_px, T* row);

}  // namespace d3p
