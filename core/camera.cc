#include "core/camera.h"

#include <cmath>
#include <sstream>

#include "core/enum_names.h"
#include "core/error.h"

namespace d3p {

int NumDistortionParams(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return 0;
    case DistortionModel::kOpenCV4:
      return 4;
    case DistortionModel::kOpenCV5:
      return 5;
    case DistortionModel::kOpenCV8:
      return 8;
  }
  return 0;
}

namespace {
constexpr EnumNames<DistortionModel, 4> kDistortionModelNames{
    {{{DistortionModel::kNone, "pinhole"},
      {DistortionModel::kOpenCV4, "opencv4"},
      {DistortionModel::kOpenCV5, "opencv5"},
      {DistortionModel::kOpenCV8, "opencv8"}}}};
}  // namespace

std::string_view DistortionModelName(DistortionModel model) {
  return kDistortionModelNames.Name(model);
}

std::optional<DistortionModel> ParseDistortionModel(std::string_view name) {
  return kDistortionModelNames.Parse(name);
}

std::optional<DistortionModel> DistortionModelForCount(size_t count) {
  switch (count) {
    case 0:
      return DistortionModel::kNone;
    case 4:
      return DistortionModel::kOpenCV4;
    case 5:
      return DistortionModel::kOpenCV5;
    case 8:
      return DistortionModel::kOpenCV8;
    default:
      return std::nullopt;
  }
}

Eigen::VectorXd Camera::DistortionVector() const {
  const int n = NumDistortionParams(model);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = distortion[i];
  return v;
}

void Camera::SetDistortion(const Eigen::VectorXd& coefficients) {
  const auto m = DistortionModelForCount(coefficients.size());
  D3P_REQUIRE(m.has_value()) << "distortion must have 0, 4, 5 or 8 coefficients, got "
                             << coefficients.size();
  model = *m;
  distortion.fill(0.0);
  for (int i = 0; i < coefficients.size(); ++i) distortion[i] = coefficients[i];
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool Camera::Check(std::string* why) const {
  auto fail = [&](const std::string& field, const std::string& what, double value) {
    if (why) *why = FormatInputError("", field, what, FormatDouble(value));
    return false;
  };
  const std::string sides = "1.." + std::to_string(kMaxImageSide) + " pixels";
  if (width <= 0 || width > kMaxImageSide) return fail("width", "must be " + sides, width);
  if (height <= 0 || height > kMaxImageSide) return fail("height", "must be " + sides, height);
  const double side = std::max(width, height);
  const std::string focal_range = "a real lens's focal length, " +
                                  FormatDouble(kMinFocalPerSide * side) + ".." +
                                  FormatDouble(kMaxFocalPerSide * side) + " pixels for a " +
                                  std::to_string(width) + "x" + std::to_string(height) + " image";
  auto focal_ok = [&](double f) {
    return std::isfinite(f) && f >= kMinFocalPerSide * side && f <= kMaxFocalPerSide * side;
  };
  if (!focal_ok(fx)) return fail("fx", "must be " + focal_range, fx);
  if (!focal_ok(fy)) return fail("fy", "must be " + focal_range, fy);
  // The principal point of a real (possibly cropped) lens lies within one image of the image.
  if (!(std::isfinite(cx) && cx >= -width && cx <= 2.0 * width))
    return fail("cx",
                "must lie in [-width, 2 width] = [" + std::to_string(-width) + ", " +
                    std::to_string(2 * width) + "]",
                cx);
  if (!(std::isfinite(cy) && cy >= -height && cy <= 2.0 * height))
    return fail("cy",
                "must lie in [-height, 2 height] = [" + std::to_string(-height) + ", " +
                    std::to_string(2 * height) + "]",
                cy);
  static constexpr const char* kNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (int i = 0; i < kMaxDistortionParams; ++i) {
    if (!std::isfinite(distortion[i]) || std::abs(distortion[i]) > kMaxDistortionCoefficient) {
      return fail(std::string("distortion.") + kNames[i],
                  "must lie within +-" + FormatDouble(kMaxDistortionCoefficient), distortion[i]);
    }
    if (i >= NumDistortionParams(model) && distortion[i] != 0.0) {
      return fail(std::string("distortion.") + kNames[i],
                  "must be zero beyond the model's coefficients", distortion[i]);
    }
  }
  if (!cam_from_world.rotation.coeffs().allFinite()) {
    return fail("cam_from_world.rotation", "must be finite", NAN);
  }
  const double norm = cam_from_world.rotation.norm();
  if (std::abs(norm - 1.0) > 1e-9) {
    return fail("cam_from_world.rotation", "quaternion must have unit norm", norm);
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(cam_from_world.translation[i]) ||
        std::abs(cam_from_world.translation[i]) > kMaxCameraDistanceM) {
      return fail("cam_from_world.translation",
                  "must lie within +-" + FormatDouble(kMaxCameraDistanceM) +
                      " m (translations are in metres)",
                  cam_from_world.translation[i]);
    }
  }
  return true;
}

void CheckCameraOrThrow(const Camera& camera, std::string_view source) {
  std::string why;
  if (!camera.Check(&why)) {
    ThrowInputError(source, "camera '" + camera.name + "'", why);
  }
}

namespace {

// The rational radial factor (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
// and its derivative with respect to r².
double RadialFactor(const Camera& camera, double r2, double* d_dr2) {
  const auto& d = camera.distortion;
  const double r4 = r2 * r2;
  const double a = 1 + d[0] * r2 + d[1] * r4 + d[4] * r4 * r2;
  const double b = 1 + d[5] * r2 + d[6] * r4 + d[7] * r4 * r2;
  if (d_dr2) {
    const double da = d[0] + 2 * d[1] * r2 + 3 * d[4] * r4;
    const double db = d[5] + 2 * d[6] * r2 + 3 * d[7] * r4;
    *d_dr2 = (da * b - a * db) / (b * b);
  }
  return a / b;
}

}  // namespace

Eigen::Vector2d Distort(const Camera& camera, const Eigen::Vector2d& normalized,
                        Eigen::Matrix2d* d_normalized,
                        Eigen::Matrix<double, 2, kMaxDistortionParams>* d_coefficients) {
  const double x = normalized.x(), y = normalized.y();
  const auto& d = camera.distortion;
  const double p1 = d[2], p2 = d[3];
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  double dradial_dr2 = 0;
  const double radial = RadialFactor(camera, r2, &dradial_dr2);
  const double xy = x * y;
  Eigen::Vector2d out(x * radial + 2 * p1 * xy + p2 * (r2 + 2 * x * x),
                      y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * xy);
  if (d_normalized) {
    (*d_normalized)(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
    (*d_normalized)(0, 1) = 2 * xy * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    (*d_normalized)(1, 0) = 2 * xy * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
    (*d_normalized)(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  }
  if (d_coefficients) {
    const double b = 1 + d[5] * r2 + d[6] * r4 + d[7] * r6;
    const double inv_b = 1.0 / b;
    const double c = radial * inv_b;  // a / b²
    auto& j = *d_coefficients;
    j(0, 0) = x * r2 * inv_b;
    j(1, 0) = y * r2 * inv_b;  // k1
    j(0, 1) = x * r4 * inv_b;
    j(1, 1) = y * r4 * inv_b;  // k2
    j(0, 2) = 2 * xy;
    j(1, 2) = r2 + 2 * y * y;  // p1
    j(0, 3) = r2 + 2 * x * x;
    j(1, 3) = 2 * xy;  // p2
    j(0, 4) = x * r6 * inv_b;
    j(1, 4) = y * r6 * inv_b;  // k3
    j(0, 5) = -x * r2 * c;
    j(1, 5) = -y * r2 * c;  // k4
    j(0, 6) = -x * r4 * c;
    j(1, 6) = -y * r4 * c;  // k5
    j(0, 7) = -x * r6 * c;
    j(1, 7) = -y * r6 * c;  // k6
  }
  return out;
}

Eigen::Vector2d ProjectCameraPoint(const Camera& camera, const Eigen::Vector3d& point_cam,
                                   Eigen::Matrix<double, 2, 3>* d_point_cam,
                                   Eigen::Matrix<double, 2, kMaxIntrinsics>* d_intrinsics) {
  const double inv_z = 1.0 / point_cam.z();
  const Eigen::Vector2d normalized(point_cam.x() * inv_z, point_cam.y() * inv_z);
  Eigen::Matrix2d d_distorted;
  Eigen::Matrix<double, 2, kMaxDistortionParams> d_coefficients;
  const bool want_jacobian = d_point_cam || d_intrinsics;
  const Eigen::Vector2d distorted =
      Distort(camera, normalized, want_jacobian ? &d_distorted : nullptr,
              d_intrinsics ? &d_coefficients : nullptr);
  const Eigen::Vector2d pixel(camera.fx * distorted.x() + camera.cx,
                              camera.fy * distorted.y() + camera.cy);
  if (d_point_cam) {
    Eigen::Matrix<double, 2, 3> d_normalized;
    d_normalized << inv_z, 0, -normalized.x() * inv_z, 0, inv_z, -normalized.y() * inv_z;
    Eigen::Matrix2d focal = Eigen::Vector2d(camera.fx, camera.fy).asDiagonal();
    *d_point_cam = focal * d_distorted * d_normalized;
  }
  if (d_intrinsics) {
    auto& j = *d_intrinsics;
    j.setZero();
    j(0, 0) = distorted.x();
    j(1, 1) = distorted.y();
    j(0, 2) = 1;
    j(1, 3) = 1;
    const int n = NumDistortionParams(camera.model);
    j.block(0, 4, 1, n) = camera.fx * d_coefficients.block(0, 0, 1, n);
    j.block(1, 4, 1, n) = camera.fy * d_coefficients.block(1, 0, 1, n);
  }
  return pixel;
}

CameraProjector::CameraProjector(const Camera& camera)
    : camera_(camera), rotation_(camera.cam_from_world.RotationMatrix()) {
  rotation_times_right_jacobian_ =
      rotation_ * AngleAxisRightJacobian(camera.cam_from_world.AngleAxis());
}

Eigen::Vector2d CameraProjector::Project(const Eigen::Vector3d& point_world,
                                         ProjectionJacobians* jacobians) const {
  const Eigen::Vector3d point_cam = rotation_ * point_world + camera_.cam_from_world.translation;
  if (!jacobians) return ProjectCameraPoint(camera_, point_cam);
  Eigen::Matrix<double, 2, 3> d_point_cam;
  const Eigen::Vector2d pixel =
      ProjectCameraPoint(camera_, point_cam, &d_point_cam, &jacobians->intrinsics);
  jacobians->point = d_point_cam * rotation_;
  // d(R p)/dr = −R [p]x J_r = −(R [p]x Rᵀ) R J_r = −[R p]x (R J_r).
  const Eigen::Vector3d rotated = rotation_ * point_world;
  jacobians->pose.leftCols<3>() =
      -d_point_cam * SkewMatrix(rotated) * rotation_times_right_jacobian_;
  jacobians->pose.rightCols<3>() = d_point_cam;
  return pixel;
}

Eigen::Vector2d CameraProjector::ProjectPoint(const Eigen::Vector3d& point_world,
                                              Eigen::Matrix<double, 2, 3>* d_point) const {
  const Eigen::Vector3d point_cam = rotation_ * point_world + camera_.cam_from_world.translation;
  if (!d_point) return ProjectCameraPoint(camera_, point_cam);
  Eigen::Matrix<double, 2, 3> d_point_cam;
  const Eigen::Vector2d pixel = ProjectCameraPoint(camera_, point_cam, &d_point_cam, nullptr);
  *d_point = d_point_cam * rotation_;
  return pixel;
}

Eigen::Vector2d ProjectWorldPoint(const Camera& camera, const Eigen::Vector3d& point_world,
                                  ProjectionJacobians* jacobians) {
  return CameraProjector(camera).Project(point_world, jacobians);
}

bool IsInFront(const Camera& camera, const Eigen::Vector3d& point_world, double min_depth) {
  return (camera.cam_from_world * point_world).z() > min_depth;
}

bool UnprojectOptions::Check(std::string* why) const {
  if (max_iterations < 1) {
    if (why) *why = "max_iterations must be at least 1, got " + std::to_string(max_iterations);
    return false;
  }
  if (!(tolerance_px > 0)) {
    if (why) *why = "tolerance_px must be positive, got " + FormatDouble(tolerance_px);
    return false;
  }
  return true;
}

UnprojectResult UnprojectPixel(const Camera& camera, const Eigen::Vector2d& pixel,
                               const UnprojectOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  UnprojectResult result;
  const Eigen::Vector2d target((pixel.x() - camera.cx) / camera.fx,
                               (pixel.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d focal(camera.fx, camera.fy);
  auto residual_px = [&](const Eigen::Vector2d& distorted) {
    return (distorted - target).cwiseProduct(focal).norm();
  };
  Eigen::Vector2d x = target;
  Eigen::Matrix2d jacobian;
  double residual = residual_px(Distort(camera, x));
  while (result.iterations < options.max_iterations && residual > options.tolerance_px) {
    ++result.iterations;
    const Eigen::Vector2d error = Distort(camera, x, &jacobian) - target;
    if (std::abs(jacobian.determinant()) < 1e-15) break;
    const Eigen::Vector2d step = jacobian.inverse() * error;
    // Halve the step until it reduces the residual: keeps Newton from leaping
    // past the fold of strongly distorting lenses.
    double scale = 1.0;
    bool improved = false;
    for (int halvings = 0; halvings < 30; ++halvings, scale *= 0.5) {
      const Eigen::Vector2d candidate = x - scale * step;
      const double candidate_residual = residual_px(Distort(camera, candidate));
      if (candidate_residual < residual) {
        x = candidate;
        residual = candidate_residual;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  result.normalized = x;
  result.residual_px = residual;
  // A root where the radial mapping r → r·radial(r²) is not increasing lies
  // beyond the lens' fold (the distortion turns back): not the ray that made the pixel.
  const double r2 = x.squaredNorm();
  double dradial_dr2 = 0;
  const double radial = RadialFactor(camera, r2, &dradial_dr2);
  const bool monotonic = radial > 0 && radial + 2 * r2 * dradial_dr2 > 0;
  result.converged = residual <= options.tolerance_px && monotonic;
  result.ray_cam = Eigen::Vector3d(x.x(), x.y(), 1.0).normalized();
  const Eigen::Quaterniond world_from_cam = camera.cam_from_world.rotation.conjugate();
  result.ray_world = world_from_cam * result.ray_cam;
  result.origin_world = camera.cam_from_world.InverseTranslation();
  return result;
}

}  // namespace d3p
