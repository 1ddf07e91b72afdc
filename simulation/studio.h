#pragma once

// The synthetic studio shared by tests, benchmarks and `d3p studio simulate`:
// N cameras on a ring through the corners of a 4 m × 4 m room, looking at a
// 2.5 m × 2.5 m court, with realistic intrinsics and lens distortion; a
// moving subject (a simple kinematic walking figure, or the body model driven
// by a CMU clip); and detections with controllable noise: Gaussian noise,
// outliers, missed detections, left/right swaps in one view, spurious people.
// Deterministic for its seeds; every random choice is recorded in the truth.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "core/camera.h"
#include "groundtruth/joints3d.h"

namespace d3p::simulation {

struct StudioOptions {
  int num_cameras = 4;
  double room_m = 4.0;  // the cameras stand on the circle through the room's corners
  double camera_height_m = 2.3;
  double look_at_height_m = 1.0;  // they all look at the court's centre at this height
  int width = 1600, height = 1200;
  double focal_px = 900;  // ≈ 83° horizontal field of view
  unsigned seed = 1;      // small per-camera variations of focal length, centre and distortion
};
std::vector<Camera> StudioCameras(const StudioOptions& options = {});

using Skeleton18 = std::array<Eigen::Vector3d, kNumKeypoints>;  // world (m), COCO-18 order

// A kinematic figure (1.75 m) walking an ellipse inside the court at about
// 1 m/s, swinging arms and legs; `phase` (radians) shifts it along the path.
std::vector<Skeleton18> WalkingFigure(int frames, double frame_rate, double phase = 0,
                                      double court_m = 2.5);
// The body model's keypoints driven by a BVH clip (every `step`-th frame),
// its path centred on the court.
std::vector<Skeleton18> BodyModelMotion(const BodyModel& model, const std::filesystem::path& bvh,
                                        int frames, int step);
// The same with a shape, keeping the poses (joint angles clamped into their
// limits, the root moved with the path's centring).
struct BodyMotion {
  std::vector<PoseVector> poses;
  std::vector<Skeleton18> keypoints;
};
BodyMotion BodyModelPoses(const BodyModel& model, const BodyParameters& shape,
                          const std::filesystem::path& bvh, int frames, int step);

struct DetectionNoiseOptions {
  double sigma_px = 2.0;       // Gaussian noise per axis
  double outlier_rate = 0.10;  // share of detected keypoints moved far away
  double outlier_min_px = 50, outlier_max_px = 200;
  double miss_rate = 0.05;     // share of keypoints not detected
  int swap_view = -1;          // the view whose detector swaps left and right (−1: none)
  double swap_rate = 0.3;      // share of that view's frames swapped (whole body or legs only)
  double spurious_rate = 0.0;  // chance per view and frame of a person seen in that view only
  unsigned seed = 7;
};

// What the noise did, per frame and view, to the subject's detection.
struct DetectionTruth {
  std::vector<std::vector<std::uint32_t>>
      outliers;  // [frame][view]: bit k = keypoint k is an outlier
  std::vector<std::vector<unsigned char>> swapped;  // [frame][view]: SwapGroup bits applied
  std::vector<std::vector<int>>
      subject;  // [frame][view]: the subject's index among the people (−1: not seen)
};

// Projects `people` (people[0] is the subject; each a trajectory of equal
// length) into every camera and applies the noise. Keypoints behind a
// camera or outside its image are not detected. Frame ids are 0, 1, ...
std::vector<FrameDetections> SimulateDetections(const std::vector<Camera>& cameras,
                                                const std::vector<std::vector<Skeleton18>>& people,
                                                const DetectionNoiseOptions& noise,
                                                DetectionTruth* truth = nullptr);

}  // namespace d3p::simulation
