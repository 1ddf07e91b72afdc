#include "core/rigid3.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace d3p {

Rigid3d Rigid3d::FromAngleAxis(const Eigen::Vector3d& angle_axis,
                               const Eigen::Vector3d& translation) {
  return Rigid3d{AngleAxisToQuaternion(angle_axis), translation};
}

Rigid3d Rigid3d::FromMatrix(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  return Rigid3d{Eigen::Quaterniond(rotation).normalized(), translation};
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inverse_rotation = rotation.conjugate();
  return Rigid3d{inverse_rotation, -(inverse_rotation * translation)};
}

Eigen::Vector3d Rigid3d::AngleAxis() const { return QuaternionToAngleAxis(rotation); }

Rigid3d CamFromWorldLookingAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                              const Eigen::Vector3d& up) {
  const Eigen::Vector3d forward = (target - centre).normalized();
  const Eigen::Vector3d right = forward.cross(up);
  D3P_REQUIRE(right.norm() > 1e-9) << "view direction is parallel to the up vector";
  const Eigen::Vector3d right_unit = right.normalized();
  Eigen::Matrix3d world_from_cam;
  world_from_cam << right_unit, forward.cross(right_unit), forward;
  return Rigid3d::FromMatrix(world_from_cam.transpose(), -world_from_cam.transpose() * centre);
}

Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a) {
  return Rigid3d{(c_from_b.rotation * b_from_a.rotation).normalized(),
                 c_from_b.rotation * b_from_a.translation + c_from_b.translation};
}

Eigen::Quaterniond AngleAxisToQuaternion(const Eigen::Vector3d& angle_axis) {
  const double angle = angle_axis.norm();
  if (angle < 1e-300) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, angle_axis / angle));
}

Eigen::Vector3d QuaternionToAngleAxis(const Eigen::Quaterniond& rotation) {
  // atan2 form: accurate for small and for near-pi angles alike.
  Eigen::Quaterniond q = rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-300) return 2.0 * q.vec();
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return q.vec() * (angle / sin_half);
}

Eigen::Matrix3d AngleAxisToRotationMatrix(const Eigen::Vector3d& angle_axis) {
  return AngleAxisToQuaternion(angle_axis).toRotationMatrix();
}

Eigen::Vector3d RotationMatrixToAngleAxis(const Eigen::Matrix3d& rotation) {
  return QuaternionToAngleAxis(Eigen::Quaterniond(rotation));
}

Eigen::Matrix3d SkewMatrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d AngleAxisRightJacobian(const Eigen::Vector3d& angle_axis) {
  const double theta2 = angle_axis.squaredNorm();
  const Eigen::Matrix3d k = SkewMatrix(angle_axis);
  double a, b;  // J_r = I − a [r]x + b [r]x²
  if (theta2 < 1e-8) {
    // Series of (1 − cos θ)/θ² and (θ − sin θ)/θ³.
    a = 0.5 - theta2 / 24;
    b = 1.0 / 6 - theta2 / 120;
  } else {
    const double theta = std::sqrt(theta2);
    a = (1 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Eigen::Matrix3d::Identity() - a * k + b * k * k;
}

Eigen::Matrix3d AngleAxisRotatePointJacobian(const Eigen::Vector3d& angle_axis,
                                             const Eigen::Vector3d& point) {
  return -AngleAxisToRotationMatrix(angle_axis) * SkewMatrix(point) *
         AngleAxisRightJacobian(angle_axis);
}

bool IsRotationMatrix(const Eigen::Matrix3d& rotation, double tolerance, std::string* why) {
  if (!rotation.allFinite()) {
    if (why) *why = "has non-finite entries";
    return false;
  }
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthogonality > tolerance) {
    if (why) {
      std::ostringstream s;
      s << "is not orthonormal (max |RᵀR − I| = " << orthogonality << ")";
      *why = s.str();
    }
    return false;
  }
  if (rotation.determinant() < 0) {
    if (why) *why = "is a reflection (determinant -1), not a rotation";
    return false;
  }
  return true;
}

}  // namespace d3p
