#pragma once

// Rigid transforms and rotation helpers. A Rigid3d named b_from_a maps points
// in frame a into frame b: p_b = b_from_a * p_a. Rotations are unit quaternions
// inside; parameter vectors use axis-angle (Rodrigues) vectors in radians.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace d3p {

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  static Rigid3d FromAngleAxis(const Eigen::Vector3d& angle_axis,
                               const Eigen::Vector3d& translation);
  static Rigid3d FromMatrix(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  Rigid3d Inverse() const;
  Eigen::Matrix3d RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Vector3d AngleAxis() const;
  // Position of frame a's origin expressed in frame b... inverted: for
  // cam_from_world this is the camera centre in world coordinates.
  Eigen::Vector3d InverseTranslation() const { return -(rotation.conjugate() * translation); }
};

// cam_from_world of a camera at `centre` looking at `target` (camera x right,
// y down, z forward), level with respect to `up`. Throws when the view
// direction is parallel to `up`.
Rigid3d CamFromWorldLookingAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                              const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

// c_from_a = c_from_b * b_from_a.
Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a);

Eigen::Matrix3d AngleAxisToRotationMatrix(const Eigen::Vector3d& angle_axis);
Eigen::Vector3d RotationMatrixToAngleAxis(const Eigen::Matrix3d& rotation);
Eigen::Quaterniond AngleAxisToQuaternion(const Eigen::Vector3d& angle_axis);
Eigen::Vector3d QuaternionToAngleAxis(const Eigen::Quaterniond& rotation);

// [v]x, so that SkewMatrix(a) * b == a.cross(b).
Eigen::Matrix3d SkewMatrix(const Eigen::Vector3d& v);

// The right Jacobian of SO(3) at r: d(R(r) p)/dr = −R(r) [p]x J_r(r).
// Depends on r only, so pose Jacobians of many points share it.
Eigen::Matrix3d AngleAxisRightJacobian(const Eigen::Vector3d& angle_axis);

// d(R(r) * point)/dr for the axis-angle vector r, exact (Gallego & Yezzi 2015).
Eigen::Matrix3d AngleAxisRotatePointJacobian(const Eigen::Vector3d& angle_axis,
                                             const Eigen::Vector3d& point);

// True when `rotation` is orthonormal with determinant +1 within `tolerance`
// (max abs entry of RᵀR − I); otherwise false with the reason in *why.
bool IsRotationMatrix(const Eigen::Matrix3d& rotation, double tolerance, std::string* why);

}  // namespace d3p
