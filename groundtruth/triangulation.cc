#include "groundtruth/triangulation.h"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "core/enum_names.h"
#include "core/error.h"

namespace d3p {

bool TriangulationOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(min_ray_angle_deg >= 0 && min_ray_angle_deg < 90))
    return fail("min_ray_angle_deg must be in [0, 90), got " + FormatDouble(min_ray_angle_deg));
  if (!(min_depth_m >= 0))
    return fail("min_depth_m must be non-negative, got " + FormatDouble(min_depth_m));
  if (max_iterations < 0)
    return fail("max_iterations must be non-negative, got " + std::to_string(max_iterations));
  if (!(step_tolerance_m > 0))
    return fail("step_tolerance_m must be positive, got " + FormatDouble(step_tolerance_m));
  return true;
}

namespace {
constexpr EnumNames<TriangulationStatus, 5> kTriangulationStatusNames{
    {{{TriangulationStatus::kOk, "ok"},
      {TriangulationStatus::kTooFewViews, "too_few_views"},
      {TriangulationStatus::kNearParallel, "near_parallel"},
      {TriangulationStatus::kBehindCamera, "behind_camera"},
      {TriangulationStatus::kSingular, "singular"}}}};
}  // namespace

std::string_view TriangulationStatusName(TriangulationStatus status) {
  return kTriangulationStatusNames.Name(status);
}

Triangulator::Triangulator(std::vector<Camera> cameras, const TriangulationOptions& options)
    : cameras_(std::move(cameras)), options_(options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "triangulation options: " << why;
  for (const Camera& c : cameras_) {
    CheckCameraOrThrow(c, "triangulation");
    rotations_.push_back(c.cam_from_world.RotationMatrix());
    centres_.push_back(c.cam_from_world.InverseTranslation());
  }
  min_cos_ = std::cos(options.min_ray_angle_deg * std::numbers::pi / 180);
}

ViewRay Triangulator::Ray(int view, const Eigen::Vector2d& pixel, double sigma_px) const {
  D3P_REQUIRE(view >= 0 && view < num_views())
      << "view " << view << " of " << num_views() << " cameras";
  D3P_REQUIRE(sigma_px > 0) << "detection sigma " << sigma_px << " px";
  return {view, pixel, UnprojectPixel(cameras_[view], pixel).normalized, sigma_px};
}

Eigen::Vector2d Triangulator::Project(int view, const Eigen::Vector3d& point) const {
  return ProjectCameraPoint(cameras_[view],
                            rotations_[view] * point + cameras_[view].cam_from_world.translation);
}

double Triangulator::ReprojectionError(const ViewRay& ray, const Eigen::Vector3d& point) const {
  return (Project(ray.view, point) - ray.pixel).norm();
}

double Triangulator::Depth(int view, const Eigen::Vector3d& point) const {
  return rotations_[view].row(2).dot(point) + cameras_[view].cam_from_world.translation.z();
}

double Triangulator::MinRayCosine(std::span<const ViewRay> rays) const {
  double min_cos = 1;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Eigen::Vector3d di =
        (rotations_[rays[i].view].transpose() * rays[i].normalized.homogeneous()).normalized();
    for (size_t j = i + 1; j < rays.size(); ++j) {
      const Eigen::Vector3d dj =
          (rotations_[rays[j].view].transpose() * rays[j].normalized.homogeneous()).normalized();
      min_cos = std::min(min_cos, di.dot(dj));
    }
  }
  return min_cos;
}

bool Triangulator::InFrontOfAll(std::span<const ViewRay> rays, const Eigen::Vector3d& point) const {
  for (const ViewRay& r : rays) {
    if (!(Depth(r.view, point) > options_.min_depth_m)) return false;
  }
  return true;
}

TriangulatedPoint Triangulator::Linear(std::span<const ViewRay> rays) const {
  TriangulatedPoint out;
  if (rays.size() < 2) return out;
  // Two rows per view, (x r₃ − r₁)·X = x t₃ − t₁ (and y), solved in the
  // least-squares sense. Each row is weighted by f/σ over the point's depth,
  // so it counts as its reprojection error in units of the noise; the
  // depths come from a first, unit-depth solve.
  auto solve = [&](const Eigen::Vector3d* previous, Eigen::Vector3d* x) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const ViewRay& r : rays) {
      const Eigen::Matrix3d& R = rotations_[r.view];
      const Eigen::Vector3d& t = cameras_[r.view].cam_from_world.translation;
      const Camera& c = cameras_[r.view];
      double w = 0.5 * (c.fx + c.fy) / r.sigma_px;
      if (previous)
        w /= std::max(Depth(r.view, *previous),
                      options_.min_depth_m > 0 ? options_.min_depth_m : 1e-3);
      const double w2 = w * w;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d a = r.normalized[k] * R.row(2).transpose() - R.row(k).transpose();
        const double b = t[k] - r.normalized[k] * t.z();
        h.noalias() += w2 * a * a.transpose();
        g += w2 * b * a;
      }
    }
    bool invertible = false;
    Eigen::Matrix3d inverse;
    double determinant = 0;
    h.computeInverseAndDetWithCheck(inverse, determinant, invertible,
                                    1e-12 * h.squaredNorm() * std::sqrt(h.squaredNorm()));
    if (!invertible) return false;
    *x = inverse * g;
    return x->allFinite();
  };
  Eigen::Vector3d first;
  if (!solve(nullptr, &first)) {
    out.status = TriangulationStatus::kSingular;
    return out;
  }
  out.point = first;
  const double min_cos = MinRayCosine(rays);
  out.max_ray_angle_deg = std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180 / std::numbers::pi;
  if (min_cos > min_cos_) {
    out.status = TriangulationStatus::kNearParallel;
    return out;
  }
  Eigen::Vector3d second;
  if (InFrontOfAll(rays, first) && solve(&first, &second)) out.point = second;
  out.status =
      InFrontOfAll(rays, out.point) ? TriangulationStatus::kOk : TriangulationStatus::kBehindCamera;
  return out;
}

TriangulatedPoint Triangulator::Triangulate(std::span<const ViewRay> rays) const {
  TriangulatedPoint out = Linear(rays);
  if (!out.ok()) return out;
  // Gauss-Newton on Σ |project(X) − pixel|² / σ², with step halving.
  auto cost_and_normal = [&](const Eigen::Vector3d& x, Eigen::Matrix3d* h, Eigen::Vector3d* g) {
    double cost = 0;
    if (h) h->setZero();
    if (g) g->setZero();
    for (const ViewRay& r : rays) {
      const Eigen::Vector3d pc =
          rotations_[r.view] * x + cameras_[r.view].cam_from_world.translation;
      Eigen::Matrix<double, 2, 3> d_pc;
      const Eigen::Vector2d e =
          ProjectCameraPoint(cameras_[r.view], pc, h ? &d_pc : nullptr) - r.pixel;
      const double w = 1 / (r.sigma_px * r.sigma_px);
      cost += w * e.squaredNorm();
      if (h) {
        const Eigen::Matrix<double, 2, 3> j = d_pc * rotations_[r.view];
        h->noalias() += w * j.transpose() * j;
        g->noalias() += w * j.transpose() * e;
      }
    }
    return cost;
  };
  Eigen::Matrix3d h;
  Eigen::Vector3d g;
  double cost = cost_and_normal(out.point, &h, &g);
  for (int it = 0; it < options_.max_iterations; ++it) {
    const Eigen::Vector3d step = -h.ldlt().solve(g);
    if (!step.allFinite()) break;
    double scale = 1;
    bool better = false;
    for (int halving = 0; halving < 6 && !better; ++halving, scale *= 0.5) {
      const Eigen::Vector3d trial = out.point + scale * step;
      const double trial_cost = cost_and_normal(trial, nullptr, nullptr);
      if (trial_cost <= cost) {
        out.point = trial;
        cost = trial_cost;
        better = true;
      }
    }
    ++out.iterations;
    if (!better || scale * step.norm() < options_.step_tolerance_m) {
      cost_and_normal(out.point, &h, &g);
      break;
    }
    cost = cost_and_normal(out.point, &h, &g);
  }
  // The rays' angle is Linear()'s; the refined point must still be in front.
  if (!InFrontOfAll(rays, out.point)) {
    out.status = TriangulationStatus::kBehindCamera;
    return out;
  }
  bool invertible = false;
  double determinant = 0;
  h.computeInverseAndDetWithCheck(out.covariance, determinant, invertible, 0.0);
  if (!invertible || !out.covariance.allFinite()) out.status = TriangulationStatus::kSingular;
  out.covariance =
      0.5 * (out.covariance + out.covariance.transpose()).eval();  // exactly symmetric, as stored
  return out;
}

}  // namespace d3p
