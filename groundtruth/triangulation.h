#pragma once

// One point seen by several calibrated cameras: a weighted linear DLT on
// undistorted, normalised rays, then Gauss-Newton on the reprojection error
// through each camera's full distortion model, with the point's covariance
// from the Jacobian and the detections' noise. Degenerate geometry (rays
// nearly parallel, the point behind or at a camera, a singular system) is
// reported in the status, never returned as a point.
//
// World points in metres, pixels as everywhere in d3p (docs/conventions.md).

#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera.h"

namespace d3p {

// A detection of the point in one view, undistorted once so that every view
// set it takes part in reuses the ray.
struct ViewRay {
  int view = -1;                                         // index into the Triangulator's cameras
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // as detected
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();  // undistorted (x/z, y/z)
  double sigma_px = 1;  // the detection's noise, 1σ per axis (pixels)
};

struct TriangulationOptions {
  // The widest angle between two of the rays used must reach this (degrees):
  // below it depth is unobservable and the point is not returned.
  double min_ray_angle_deg = 2.0;
  double min_depth_m = 0.05;  // the point must lie this far in front of every camera used
  int max_iterations = 10;    // Gauss-Newton steps after the DLT
  double step_tolerance_m = 1e-9;

  bool Check(std::string* why) const;
};

enum class TriangulationStatus { kOk, kTooFewViews, kNearParallel, kBehindCamera, kSingular };
// "ok", "too_few_views", "near_parallel", "behind_camera", "singular".
std::string_view TriangulationStatusName(TriangulationStatus status);

struct TriangulatedPoint {
  TriangulationStatus status = TriangulationStatus::kTooFewViews;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // world (m); meaningful when ok()
  Eigen::Matrix3d covariance =
      Eigen::Matrix3d::Zero();   // m², from the rays' sigma_px (refined points only)
  double max_ray_angle_deg = 0;  // between the two rays furthest apart
  int iterations = 0;            // Gauss-Newton steps taken
  bool ok() const { return status == TriangulationStatus::kOk; }
};

// Owns copies of the cameras. Allocation-free after construction; safe to
// use from several threads at once.
class Triangulator {
 public:
  explicit Triangulator(std::vector<Camera> cameras, const TriangulationOptions& options = {});

  int num_views() const { return static_cast<int>(cameras_.size()); }
  const Camera& camera(int view) const { return cameras_[view]; }
  const TriangulationOptions& options() const { return options_; }

  // The ray of a detection (distortion undone by Newton iteration).
  ViewRay Ray(int view, const Eigen::Vector2d& pixel, double sigma_px) const;
  // The weighted linear DLT alone, with the same degeneracy checks (no covariance).
  TriangulatedPoint Linear(std::span<const ViewRay> rays) const;
  // The DLT refined through the distortion model, with covariance.
  TriangulatedPoint Triangulate(std::span<const ViewRay> rays) const;
  // World point → pixel of `view`, and the distance to a detection (pixels).
  Eigen::Vector2d Project(int view, const Eigen::Vector3d& point) const;
  double ReprojectionError(const ViewRay& ray, const Eigen::Vector3d& point) const;
  // Depth of a world point along `view`'s optical axis (m).
  double Depth(int view, const Eigen::Vector3d& point) const;

 private:
  // The cosine of the angle between the widest pair of rays (1 for fewer than two).
  double MinRayCosine(std::span<const ViewRay> rays) const;
  // Whether the point lies more than min_depth_m in front of every ray's camera.
  bool InFrontOfAll(std::span<const ViewRay> rays, const Eigen::Vector3d& point) const;

  std::vector<Camera> cameras_;
  std::vector<Eigen::Matrix3d> rotations_;  // cam_from_world's
  std::vector<Eigen::Vector3d> centres_;    // world
  TriangulationOptions options_;
  double min_cos_;  // cos(min_ray_angle_deg)
};

}  // namespace d3p
