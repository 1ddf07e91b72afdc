#pragma once

// Pinhole camera with OpenCV distortion (k1 k2 p1 p2 [k3 [k4 k5 k6]]).
//
// Pixels follow OpenCV: (0,0) is the centre of the top-left pixel. The camera
// frame is x right, y down, z forward; `cam_from_world` maps world points (m)
// into it. The intrinsics vector is [fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6],
// truncated to NumIntrinsics(). This covers mrcal's LENSMODEL_PINHOLE and
// OPENCV4/5/8 and COLMAP's SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL,
// OPENCV and FULL_OPENCV.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "core/rigid3.h"

namespace d3p {

enum class DistortionModel { kNone, kOpenCV4, kOpenCV5, kOpenCV8 };

inline constexpr int kMaxDistortionParams = 8;

// The bounds of a real camera that Camera::Check holds every camera to
// (docs/resume.md, "Ranges"): image sides, focal length per pixel of the long
// side (a field of view of about 176 degrees down to 0.06), distortion
// coefficients, and the camera's distance from the world origin.
inline constexpr int kMaxImageSide = 65536;
inline constexpr double kMinFocalPerSide = 0.01;
inline constexpr double kMaxFocalPerSide = 1000;
inline constexpr double kMaxDistortionCoefficient = 1000;
inline constexpr double kMaxCameraDistanceM = 1e7;  // Earth-centred coordinates fit
inline constexpr int kMaxIntrinsics = 4 + kMaxDistortionParams;

int NumDistortionParams(DistortionModel model);
// "pinhole", "opencv4", "opencv5", "opencv8".
std::string_view DistortionModelName(DistortionModel model);
std::optional<DistortionModel> ParseDistortionModel(std::string_view name);
// The model with `count` coefficients (0, 4, 5 or 8); nullopt otherwise.
std::optional<DistortionModel> DistortionModelForCount(size_t count);

struct Camera {
  std::string name;
  int width = 0;   // pixels
  int height = 0;  // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;
  DistortionModel model = DistortionModel::kNone;
  // k1 k2 p1 p2 k3 k4 k5 k6; coefficients beyond the model's count are zero.
  std::array<double, kMaxDistortionParams> distortion{};
  Rigid3d cam_from_world;

  int NumIntrinsics() const { return 4 + NumDistortionParams(model); }
  // The model's distortion coefficients (4, 5 or 8 of them; none for pinhole).
  Eigen::VectorXd DistortionVector() const;
  // Sets model and coefficients from a vector of 0, 4, 5 or 8 numbers.
  void SetDistortion(const Eigen::VectorXd& coefficients);
  Eigen::Matrix3d K() const;

  // Valid when every number is finite and within the bounds above (the
  // principal point within one image of the image), the distortion has no
  // coefficient beyond its model, and the rotation is a unit quaternion (within 1e-9).
  bool Check(std::string* why) const;
};

// Throws d3p::Error "<source>: <camera name>: <why>" when !camera.Check().
void CheckCameraOrThrow(const Camera& camera, std::string_view source);

// Jacobians of a projected pixel (rows u, v). Pose parameters are the
// axis-angle vector r and translation t of cam_from_world, in that order.
// Only the first NumIntrinsics() columns of `intrinsics` are meaningful.
struct ProjectionJacobians {
  Eigen::Matrix<double, 2, 3> point;                    // d pixel / d point (world)
  Eigen::Matrix<double, 2, 6> pose;                     // d pixel / d (r, t)
  Eigen::Matrix<double, 2, kMaxIntrinsics> intrinsics;  // d pixel / d intrinsics
};

// Applies the distortion to normalised coordinates (x/z, y/z). Optional
// Jacobians w.r.t. the normalised point and w.r.t. k1..k6, p1, p2 (in storage order).
Eigen::Vector2d Distort(const Camera& camera, const Eigen::Vector2d& normalized,
                        Eigen::Matrix2d* d_normalized = nullptr,
                        Eigen::Matrix<double, 2, kMaxDistortionParams>* d_coefficients = nullptr);

// Camera-frame point → pixel. Points with z <= 0 give a meaningless pixel;
// see IsInFront(). Allocation-free.
Eigen::Vector2d ProjectCameraPoint(
    const Camera& camera, const Eigen::Vector3d& point_cam,
    Eigen::Matrix<double, 2, 3>* d_point_cam = nullptr,
    Eigen::Matrix<double, 2, kMaxIntrinsics>* d_intrinsics = nullptr);

// Projects many points through one camera: the pose's rotation matrix and its
// axis-angle right Jacobian are computed once. Holds a reference to `camera`,
// which must outlive it and not change. Allocation-free.
class CameraProjector {
 public:
  explicit CameraProjector(const Camera& camera);
  // World point → pixel, with all Jacobians on request.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_world,
                          ProjectionJacobians* jacobians = nullptr) const;
  // World point → pixel with d pixel / d point only (fitting what the camera
  // sees, the camera fixed).
  Eigen::Vector2d ProjectPoint(const Eigen::Vector3d& point_world,
                               Eigen::Matrix<double, 2, 3>* d_point) const;
  // The point's depth: its camera-frame z.
  double Depth(const Eigen::Vector3d& point_world) const {
    return rotation_.row(2).dot(point_world) + camera_.cam_from_world.translation.z();
  }

 private:
  const Camera& camera_;
  Eigen::Matrix3d rotation_;
  Eigen::Matrix3d rotation_times_right_jacobian_;  // R(r) J_r(r)
};

// World point → pixel, with all Jacobians on request (a one-point CameraProjector).
Eigen::Vector2d ProjectWorldPoint(const Camera& camera, const Eigen::Vector3d& point_world,
                                  ProjectionJacobians* jacobians = nullptr);

// True when the world point lies in front of the camera (z > min_depth).
bool IsInFront(const Camera& camera, const Eigen::Vector3d& point_world, double min_depth = 1e-9);

struct UnprojectOptions {
  int max_iterations = 50;      // Newton steps to undo the distortion
  double tolerance_px = 1e-10;  // stop when re-projection is this close (pixels)

  bool Check(std::string* why) const;
};

struct UnprojectResult {
  Eigen::Vector2d normalized = Eigen::Vector2d::Zero();    // undistorted (x/z, y/z)
  Eigen::Vector3d ray_cam = Eigen::Vector3d::UnitZ();      // unit direction, camera frame
  Eigen::Vector3d ray_world = Eigen::Vector3d::UnitZ();    // unit direction, world frame
  Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();  // camera centre
  bool converged = false;
  int iterations = 0;
  double residual_px = 0;  // |project(ray) − pixel| at the end
};

// Pixel → viewing ray, undoing distortion by damped Newton iteration. Where
// the distortion has no preimage for the pixel inside the lens' monotonic
// region (beyond its fold), converged is false and the best iterate is returned.
UnprojectResult UnprojectPixel(const Camera& camera, const Eigen::Vector2d& pixel,
                               const UnprojectOptions& options = {});

}  // namespace d3p
