#include "solver/pose_energy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "body/mesh_topology.h"
#include "core/error.h"

namespace d3p {
namespace {

constexpr double kMinDepthM = 0.05;  // a point nearer the camera than this takes no part

bool Positive(double w) { return std::isfinite(w) && w >= 0; }

double FocalLength(const Camera& camera) { return std::sqrt(camera.fx * camera.fy); }

// One vertex per voxel of the rest body, the one nearest the voxel's centre.
std::vector<int> VoxelSubsample(const std::vector<Eigen::Vector3d>& vertices, double voxel) {
  std::map<std::array<long, 3>, std::pair<double, int>> best;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d g = vertices[i] / voxel;
    const std::array<long, 3> key{std::lround(std::floor(g.x())), std::lround(std::floor(g.y())),
                                  std::lround(std::floor(g.z()))};
    const Eigen::Vector3d centre =
        Eigen::Vector3d(static_cast<double>(key[0]), static_cast<double>(key[1]),
                        static_cast<double>(key[2])) +
        Eigen::Vector3d::Constant(0.5);
    const double d = (g - centre).squaredNorm();
    auto [it, inserted] = best.try_emplace(key, d, int(i));
    if (!inserted && d < it->second.first) it->second = {d, int(i)};
  }
  std::vector<int> picked;
  for (const auto& [key, entry] : best) picked.push_back(entry.second);
  std::sort(picked.begin(), picked.end());
  return picked;
}

}  // namespace

bool EnergyWeights::Check(std::string* why) const {
  const std::pair<const char*, double> all[] = {{"data", data},
                                                {"prior", prior},
                                                {"keypoints_2d", keypoints_2d},
                                                {"orientation_3d", orientation_3d},
                                                {"iuv", iuv},
                                                {"mask", mask},
                                                {"mask_reverse", mask_reverse},
                                                {"pose_prior", pose_prior},
                                                {"limits", limits},
                                                {"shape_prior", shape_prior},
                                                {"temporal", temporal}};
  for (const auto& [name, w] : all) {
    if (!Positive(w)) {
      *why = std::string("weight ") + name + " must be finite and non-negative, got " +
             FormatDouble(w);
      return false;
    }
  }
  return true;
}

double EnergyWeights::Of(EnergyTerm term) const {
  switch (term) {
    case EnergyTerm::kKeypoints2d:
      return data * keypoints_2d;
    case EnergyTerm::kMask:
      return data * mask;
    case EnergyTerm::kMaskReverse:
      return data * mask_reverse;
    case EnergyTerm::kOrientation:
      return data * orientation_3d;
    case EnergyTerm::kIuv:
      return data * iuv;
    case EnergyTerm::kPosePrior:
      return prior * pose_prior;
    case EnergyTerm::kLimits:
      return prior * limits;
    case EnergyTerm::kShapePrior:
      return prior * shape_prior;
    case EnergyTerm::kTemporal:
      return temporal;
  }
  return 0;
}

bool RobustLossOptions::Check(std::string* why) const {
  if (!(std::isfinite(scale) && scale > 0)) {
    *why = "robust loss scale must be positive, got " + FormatDouble(scale);
    return false;
  }
  return true;
}

double RobustLossOptions::Rho(double s, double* derivative) const {
  const double a2 = scale * scale;
  switch (loss) {
    case RobustLoss::kTrivial:
      *derivative = 1;
      return s;
    case RobustLoss::kHuber:
      if (s <= a2) {
        *derivative = 1;
        return s;
      } else {
        const double r = std::sqrt(s);
        *derivative = scale / r;
        return 2 * scale * r - a2;
      }
    case RobustLoss::kCauchy:
      *derivative = 1 / (1 + s / a2);
      return a2 * std::log1p(s / a2);
  }
  *derivative = 1;
  return s;
}

bool MaskTermOptions::Check(std::string* why) const {
  if (!(voxel_m >= 0.001 && voxel_m <= 0.5)) {
    *why = "mask voxel_m must lie in [0.001, 0.5] m, got " + FormatDouble(voxel_m);
    return false;
  }
  if (!(rim_cosine > 0 && rim_cosine <= 1)) {
    *why = "mask rim_cosine must lie in (0, 1], got " + FormatDouble(rim_cosine);
    return false;
  }
  return true;
}

bool PoseEnergyOptions::Check(std::string* why) const {
  return weights.Check(why) && keypoint_loss.Check(why) && mask.Check(why);
}

// What one Evaluate() works with.
struct PoseEnergy::Context {
  ResidualSink* sink;
  TermCosts* costs;
  int n;  // unknowns
  ResidualSink::Residual r;
  ResidualSink::Rows j;
  Eigen::Matrix<double, 3, kMaxUnknowns> point_jacobian;

  // j = a · (the point's Jacobian), with fixed sizes where the shape is fixed.
  template <int R>
  void SetRows(const Eigen::Matrix<double, R, 3>& a) {
    j.resize(R, n);
    if (n == kNumPoseDofs) {
      j.template leftCols<kNumPoseDofs>().noalias() =
          a * point_jacobian.template leftCols<kNumPoseDofs>();
    } else {
      j.noalias() = a * point_jacobian;
    }
  }
  // Adds a block of squared norm s already weighted by `w` (ρ applied by the caller).
  void Add(EnergyTerm term, double cost) {
    (*costs)[size_t(term)] += cost;
    if (sink) sink->Add(term, cost, r, j);
  }
};

PoseEnergy::PoseEnergy(const BodyModel& model, const PosePrior* prior,
                       const PoseEnergyOptions& options)
    : model_(model), prior_(prior), options_(options), evaluator_(model) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "pose energy options: " << why;
  const std::vector<Eigen::Vector3d>& rest = model.mesh.rest_vertices;
  if (options.mask.vertices == MaskVertices::kAll) {
    mask_vertices_.resize(rest.size());
    for (size_t i = 0; i < rest.size(); ++i) mask_vertices_[i] = int(i);
  } else {
    mask_vertices_ = VoxelSubsample(rest, options.mask.voxel_m);
    // Hands are small against the voxel: sampled three times finer, their
    // outline (a wrist's turn, the fingers) counts too.
    std::vector<bool> on_hand(rest.size(), false);
    for (int t = 0; t < model.num_triangles(); ++t) {
      if (!IsHandChart(model.triangle_charts[size_t(t)])) continue;
      for (int v : model.triangles[size_t(t)]) on_hand[size_t(v)] = true;
    }
    std::vector<Eigen::Vector3d> hand_points;
    std::vector<int> hand_index;
    for (size_t i = 0; i < rest.size(); ++i) {
      if (on_hand[i]) hand_points.push_back(rest[i]), hand_index.push_back(int(i));
    }
    for (int k : VoxelSubsample(hand_points, options.mask.voxel_m / 3)) {
      mask_vertices_.push_back(hand_index[size_t(k)]);
    }
    std::sort(mask_vertices_.begin(), mask_vertices_.end());
    mask_vertices_.erase(std::unique(mask_vertices_.begin(), mask_vertices_.end()),
                         mask_vertices_.end());
  }
  const std::vector<Eigen::Vector3d> normals = VertexNormals(rest, model.triangles);
  for (int v : mask_vertices_) {
    mask_normals_rest_.push_back(normals[size_t(v)]);
    const auto& w = model.mesh.influence_weights[size_t(v)];
    const auto& jt = model.mesh.influence_joints[size_t(v)];
    int best = 0;
    for (int k = 1; k < kMaxInfluences; ++k) {
      if (jt[size_t(k)] >= 0 && w[size_t(k)] > w[size_t(best)]) best = k;
    }
    mask_vertex_joint_.push_back(jt[size_t(best)]);
  }
  if (prior_) {
    for (const PosePriorPart& part : prior_->parts) prior_maps_.push_back(part.ResidualMap());
  }
  evaluator_.EvaluateKeypoints(BodyParameters{});
  for (int j = 0; j < evaluator_.kinematics().skeleton().num_joints(); ++j) {
    rest_joint_rotations_.push_back(evaluator_.kinematics().world_from_joint(j).linear());
  }
}

int PoseEnergy::num_unknowns() const {
  return options_.shape == ShapeUnknowns::kFree ? kMaxUnknowns : kNumPoseDofs;
}

Eigen::VectorXd PoseEnergy::Pack(const BodyParameters& p) const {
  Eigen::VectorXd x(num_unknowns());
  x.head<kNumPoseDofs>() = p.pose;
  if (options_.shape == ShapeUnknowns::kFree) {
    x.segment<kNumBoneScales>(kNumPoseDofs) = p.alpha;
    x.tail<kNumShapeOffsets>() = p.beta;
  }
  return x;
}

void PoseEnergy::Unpack(const Eigen::VectorXd& x, BodyParameters* p) const {
  p->pose = x.head<kNumPoseDofs>();
  if (options_.shape == ShapeUnknowns::kFree) {
    p->alpha = x.segment<kNumBoneScales>(kNumPoseDofs);
    p->beta = x.tail<kNumShapeOffsets>();
  }
}

void PoseEnergy::SetFrame(const FrameObservation& frame) {
  for (size_t v = 0; v < frame.views.size(); ++v) {
    const ViewObservation& view = frame.views[v];
    const std::string where = "view " + std::to_string(v) + " (" + view.camera.name + ")";
    std::string why;
    D3P_REQUIRE(view.camera.Check(&why)) << where << ": camera: " << why;
    for (int k = 0; k < kNumKeypoints; ++k) {
      const Keypoint2D& p = view.keypoints[size_t(k)];
      D3P_REQUIRE(std::isfinite(p.confidence) && p.confidence >= 0 &&
                  (p.confidence == 0 || (std::isfinite(p.x) && std::isfinite(p.y))))
          << where << ": keypoint " << KeypointNames()[size_t(k)] << ": not a finite pixel ("
          << FormatDouble(p.x) << ", " << FormatDouble(p.y) << ") with confidence "
          << FormatDouble(p.confidence);
    }
    if (view.mask) {
      D3P_REQUIRE(view.mask->width() == view.camera.width &&
                  view.mask->height() == view.camera.height)
          << where << ": mask is " << view.mask->width() << "x" << view.mask->height()
          << " but the camera's image is " << view.camera.width << "x" << view.camera.height;
    }
    for (int l = 0; l < kNumLimbs; ++l) {
      const double c = view.limb_confidence[size_t(l)];
      D3P_REQUIRE(std::isfinite(c) && c >= 0 &&
                  (c == 0 || std::abs(view.limb_directions[size_t(l)].norm() - 1) < 1e-3))
          << where << ": limb " << l << ": a direction needs unit length and a finite confidence";
    }
  }
  frame_ = &frame;
  iuv_points_.assign(frame.views.size(), {});
  bool any_iuv = false;
  for (const ViewObservation& view : frame.views) any_iuv = any_iuv || !view.iuv.empty();
  if (any_iuv && !charts_) charts_ = std::make_unique<ChartLookup>(model_);
  for (size_t v = 0; v < frame.views.size(); ++v) {
    for (const IuvSample& s : frame.views[v].iuv) {
      const std::optional<SurfacePoint> p = charts_->Find(s.chart, s.uv);
      iuv_points_[v].push_back(p ? *p : SurfacePoint{});
    }
  }
  projected_.resize(frame.views.size());
  reverse_dead_zone_.assign(frame.views.size(), 0.0);
}

void PoseEnergy::PointJacobian(int vertex, int keypoint,
                               Eigen::Matrix<double, 3, kMaxUnknowns>* j) const {
  PoseJacobian dp;
  AlphaJacobian da;
  BetaJacobian db;
  const bool shape = options_.shape == ShapeUnknowns::kFree;
  if (vertex >= 0) {
    evaluator_.VertexJacobians(vertex, &dp, shape ? &da : nullptr, shape ? &db : nullptr);
  } else {
    evaluator_.KeypointJacobians(keypoint, &dp, shape ? &da : nullptr, shape ? &db : nullptr);
  }
  j->leftCols<kNumPoseDofs>() = dp;
  if (shape) {
    j->middleCols<kNumBoneScales>(kNumPoseDofs) = da;
    j->rightCols<kNumShapeOffsets>() = db;
  }
}

void PoseEnergy::AddKeypoints(Context& c) {
  const double w = options_.weights.Of(EnergyTerm::kKeypoints2d);
  if (w == 0) return;
  for (const ViewObservation& view : frame_->views) {
    const CameraProjector projector(view.camera);
    const double f = FocalLength(view.camera);
    for (int k = 0; k < kNumKeypoints; ++k) {
      const Keypoint2D& observed = view.keypoints[size_t(k)];
      if (observed.confidence <= 0) continue;
      const Eigen::Vector3d& x = evaluator_.keypoints()[size_t(k)];
      if (!(projector.Depth(x) > kMinDepthM)) continue;
      Eigen::Matrix<double, 2, 3> d_pixel;
      const Eigen::Vector2d e = (projector.ProjectPoint(x, c.sink ? &d_pixel : nullptr) -
                                 Eigen::Vector2d(observed.x, observed.y)) /
                                f;
      double rho_derivative = 1;
      const double rho = options_.keypoint_loss.Rho(e.squaredNorm(), &rho_derivative);
      const double weight = w * observed.confidence;
      const double scale = std::sqrt(weight * rho_derivative);
      c.r.resize(2);
      c.r = scale * e;
      if (c.sink) {
        PointJacobian(-1, k, &c.point_jacobian);
        c.SetRows<2>((scale / f) * d_pixel);
      }
      c.Add(EnergyTerm::kKeypoints2d, weight * rho);
    }
  }
}

void PoseEnergy::AddMask(Context& c) {
  const double w_forward = options_.weights.Of(EnergyTerm::kMask);
  const double w_reverse =
      options_.mask.reverse ? options_.weights.Of(EnergyTerm::kMaskReverse) : 0;
  if (w_forward == 0 && w_reverse == 0) return;
  const size_t m = mask_vertices_.size();
  mask_points_.resize(m);
  for (size_t i = 0; i < m; ++i) mask_points_[i] = evaluator_.Vertex(mask_vertices_[i]);
  for (size_t v = 0; v < frame_->views.size(); ++v) {
    const ViewObservation& view = frame_->views[v];
    if (!view.mask || view.mask->empty()) continue;
    const CameraProjector projector(view.camera);
    const double f = FocalLength(view.camera);
    const Eigen::Vector3d centre = view.camera.cam_from_world.Inverse().translation;
    std::vector<Eigen::Vector3d>& pixels = projected_[v];  // (u, v, in front)
    pixels.resize(m);
    for (size_t i = 0; i < m; ++i) {
      const Eigen::Vector3d x = mask_points_[i];
      const bool front = projector.Depth(x) > kMinDepthM;
      pixels[i] << (front ? projector.Project(x) : Eigen::Vector2d::Zero()), front ? 1.0 : 0.0;
    }
    // Forward: every model vertex belongs inside the silhouette.
    const double forward_weight = w_forward * kReferenceSamples / double(m);
    if (forward_weight > 0) {
      for (size_t i = 0; i < m; ++i) {
        if (pixels[i].z() == 0) continue;
        Eigen::Vector2d gradient;
        const double outside =
            view.mask->Outside(pixels[i].head<2>(), c.sink ? &gradient : nullptr);
        if (outside <= 0) continue;
        // The distance to the silhouette, |π(v) − q_v| for the nearest mask point q_v.
        const double e = outside / f;
        const double s = std::sqrt(forward_weight);
        c.r.resize(1);
        c.r[0] = s * e;
        if (c.sink) {
          const Eigen::Vector3d x = mask_points_[i];
          Eigen::Matrix<double, 2, 3> d_pixel;
          projector.ProjectPoint(x, &d_pixel);
          PointJacobian(mask_vertices_[i], -1, &c.point_jacobian);
          c.SetRows<1>((s / f) * gradient.transpose() * d_pixel);
        }
        c.Add(EnergyTerm::kMask, forward_weight * e * e);
      }
    }
    if (w_reverse == 0) continue;
    // Reverse: observed outline beyond the model's rim (outside along the rim's outward image
    // normal) pulls the nearest rim vertex onto it.
    std::vector<int> rim;
    std::vector<Eigen::Vector2d> rim_normal;
    for (size_t i = 0; i < m; ++i) {
      if (pixels[i].z() == 0) continue;
      const Eigen::Vector3d x = mask_points_[i];
      const int joint = mask_vertex_joint_[i];
      const Eigen::Vector3d n = evaluator_.kinematics().world_from_joint(joint).linear() *
                                rest_joint_rotations_[size_t(joint)].transpose() *
                                mask_normals_rest_[i];
      const Eigen::Vector3d ray = (x - centre).normalized();
      if (std::abs(n.dot(ray)) >= options_.mask.rim_cosine) continue;
      const Eigen::Vector2d outward = projector.Project(x + 0.01 * n) - pixels[i].head<2>();
      if (outward.norm() < 1e-9) continue;
      rim.push_back(int(i));
      rim_normal.push_back(outward.normalized());
    }
    if (rim.empty()) continue;
    // The rim's samples lie up to about half their spacing inside the true
    // outline; only what lies beyond that dead zone pulls.
    if (!(reverse_dead_zone_[v] > 0)) {
      double depth = 0;
      for (int i : rim) depth += (view.camera.cam_from_world * mask_points_[size_t(i)]).z();
      depth /= double(rim.size());
      reverse_dead_zone_[v] = options_.mask.voxel_m * f / std::max(depth, 0.1);
    }
    const double dead_zone = reverse_dead_zone_[v];
    const std::vector<Eigen::Vector2d>& outline = view.mask->contour();
    const double reverse_weight = w_reverse * kReferenceSamples / double(outline.size());
    const double s = std::sqrt(reverse_weight);
    for (const Eigen::Vector2d& q : outline) {
      size_t best = 0;
      double best_d = INFINITY;
      for (size_t r = 0; r < rim.size(); ++r) {
        const double d = (pixels[size_t(rim[r])].head<2>() - q).squaredNorm();
        if (d < best_d) best_d = d, best = r;
      }
      const size_t i = size_t(rim[best]);
      const Eigen::Vector2d gap = pixels[i].head<2>() - q;
      const double distance = gap.norm();
      // Only outline beyond the model (along the rim's outward normal) and beyond the dead zone.
      if (rim_normal[best].dot(gap) >= 0 || distance <= dead_zone) continue;
      const double shrink = 1 - dead_zone / distance;
      const Eigen::Vector2d e = shrink * gap / f;
      c.r.resize(2);
      c.r = s * e;
      if (c.sink) {
        const Eigen::Vector3d x = mask_points_[i];
        Eigen::Matrix<double, 2, 3> d_pixel;
        projector.ProjectPoint(x, &d_pixel);
        PointJacobian(mask_vertices_[i], -1, &c.point_jacobian);
        // d e / d gap = (1 − τ/n) I + τ gap gapᵀ / n³
        const Eigen::Matrix2d de =
            shrink * Eigen::Matrix2d::Identity() +
            dead_zone * gap * gap.transpose() / (distance * distance * distance);
        c.SetRows<2>((s / f) * de * d_pixel);
      }
      c.Add(EnergyTerm::kMaskReverse, reverse_weight * e.squaredNorm());
    }
  }
}

void PoseEnergy::AddOrientations(Context& c) {
  const double w = options_.weights.Of(EnergyTerm::kOrientation);
  if (w == 0) return;
  Eigen::Matrix<double, 3, kMaxUnknowns> j_to;
  for (const ViewObservation& view : frame_->views) {
    const Eigen::Matrix3d world_from_cam =
        view.camera.cam_from_world.rotation.toRotationMatrix().transpose();
    for (int l = 0; l < kNumLimbs; ++l) {
      const double confidence = view.limb_confidence[size_t(l)];
      if (confidence <= 0) continue;
      const auto [from, to] = LimbKeypoints()[size_t(l)];
      const Eigen::Vector3d o = world_from_cam * view.limb_directions[size_t(l)];
      const Eigen::Vector3d d =
          evaluator_.keypoints()[size_t(to)] - evaluator_.keypoints()[size_t(from)];
      const double length = d.norm();
      const double s = std::sqrt(w * confidence);
      const Eigen::Vector3d e = length * o - d;
      c.r.resize(3);
      c.r = s * e;
      if (c.sink) {
        PointJacobian(-1, to, &j_to);
        PointJacobian(-1, from, &c.point_jacobian);
        const Eigen::Matrix3d de =
            length > 1e-12
                ? Eigen::Matrix3d(o * (d / length).transpose() - Eigen::Matrix3d::Identity())
                : Eigen::Matrix3d(-Eigen::Matrix3d::Identity());
        c.j.resize(3, c.n);
        c.j = s * de * (j_to - c.point_jacobian).leftCols(c.n);
      }
      c.Add(EnergyTerm::kOrientation, w * confidence * e.squaredNorm());
    }
  }
}

void PoseEnergy::AddIuv(Context& c) {
  const double w = options_.weights.Of(EnergyTerm::kIuv);
  if (w == 0) return;
  Eigen::Matrix<double, 3, kMaxUnknowns> corner;
  for (size_t v = 0; v < frame_->views.size(); ++v) {
    const ViewObservation& view = frame_->views[v];
    if (view.iuv.empty()) continue;
    const CameraProjector projector(view.camera);
    const double f = FocalLength(view.camera);
    const double weight = w * kReferenceSamples / double(view.iuv.size());
    const double s = std::sqrt(weight);
    for (size_t i = 0; i < view.iuv.size(); ++i) {
      const SurfacePoint& p = iuv_points_[v][i];
      if (p.face < 0) continue;
      const std::array<int, 3>& t = model_.triangles[size_t(p.face)];
      const double corner_weights[3] = {p.weights[0], p.weights[1], p.weights[2]};
      const bool pose_jacobian = c.sink && options_.shape == ShapeUnknowns::kFixed;
      PoseJacobian d_pose;
      const Eigen::Vector3d x =
          evaluator_.BlendedPoint(t.data(), corner_weights, 3, pose_jacobian ? &d_pose : nullptr);
      if (!(projector.Depth(x) > kMinDepthM)) continue;
      Eigen::Matrix<double, 2, 3> d_pixel;
      const Eigen::Vector2d e =
          (projector.ProjectPoint(x, c.sink ? &d_pixel : nullptr) - view.iuv[i].pixel) / f;
      c.r.resize(2);
      c.r = s * e;
      if (c.sink) {
        if (pose_jacobian) {
          c.point_jacobian.leftCols<kNumPoseDofs>() = d_pose;
        } else {
          c.point_jacobian.setZero();
          for (int k = 0; k < 3; ++k) {
            PointJacobian(t[size_t(k)], -1, &corner);
            c.point_jacobian += p.weights[k] * corner;
          }
        }
        c.SetRows<2>((s / f) * d_pixel);
      }
      c.Add(EnergyTerm::kIuv, weight * e.squaredNorm());
    }
  }
}

void PoseEnergy::AddPriors(Context& c, const BodyParameters& parameters) {
  const PoseVector& pose = parameters.pose;
  const double w_prior = options_.weights.Of(EnergyTerm::kPosePrior);
  if (prior_ && w_prior > 0) {
    const double s = std::sqrt(w_prior);
    for (size_t k = 0; k < prior_->parts.size(); ++k) {
      const PosePriorPart& part = prior_->parts[k];
      const Eigen::MatrixXd& map = prior_maps_[k];
      const auto n = static_cast<Eigen::Index>(part.dofs.size());
      Eigen::VectorXd d(n);
      for (Eigen::Index i = 0; i < n; ++i) d[i] = pose[part.dofs[size_t(i)]] - part.mean[i];
      const Eigen::VectorXd residual = map * d;
      // Blocks of up to three rows.
      for (Eigen::Index row = 0; row < n; row += 3) {
        const Eigen::Index rows = std::min<Eigen::Index>(3, n - row);
        c.r.resize(rows);
        c.r = s * residual.segment(row, rows);
        if (c.sink) {
          c.j.setZero(rows, c.n);
          for (Eigen::Index i = 0; i < n; ++i) {
            c.j.col(part.dofs[size_t(i)]) = s * map.block(row, i, rows, 1);
          }
        }
        c.Add(EnergyTerm::kPosePrior, w_prior * residual.segment(row, rows).squaredNorm());
      }
    }
  }
  const double w_limit = options_.weights.Of(EnergyTerm::kLimits);
  if (w_limit > 0) {
    const Skeleton& skeleton = evaluator_.kinematics().skeleton();
    const double s = std::sqrt(w_limit);
    for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) {
      const double e = pose[d] < skeleton.lower()[d]   ? pose[d] - skeleton.lower()[d]
                       : pose[d] > skeleton.upper()[d] ? pose[d] - skeleton.upper()[d]
                                                       : 0.0;
      if (e == 0) continue;
      c.r.resize(1);
      c.r[0] = s * e;
      if (c.sink) {
        c.j.setZero(1, c.n);
        c.j(0, d) = s;
      }
      c.Add(EnergyTerm::kLimits, w_limit * e * e);
    }
  }
  const double w_shape = options_.weights.Of(EnergyTerm::kShapePrior);
  if (options_.shape == ShapeUnknowns::kFree && w_shape > 0) {
    const double s = std::sqrt(w_shape);
    for (int k = 0; k < kNumBoneScales + kNumShapeOffsets; ++k) {
      const bool is_alpha = k < kNumBoneScales;
      const double sigma =
          is_alpha ? model_.alpha[size_t(k)].sigma : model_.beta[size_t(k - kNumBoneScales)].sigma;
      if (!(sigma > 0)) continue;
      const double value = is_alpha ? parameters.alpha[k] : parameters.beta[k - kNumBoneScales];
      const double e = value / sigma;
      c.r.resize(1);
      c.r[0] = s * e;
      if (c.sink) {
        c.j.setZero(1, c.n);
        c.j(0, kNumPoseDofs + k) = s / sigma;
      }
      c.Add(EnergyTerm::kShapePrior, w_shape * e * e);
    }
  }
  const double w_temporal = options_.weights.Of(EnergyTerm::kTemporal);
  if (frame_->previous_pose && w_temporal > 0) {
    const double s = std::sqrt(w_temporal);
    const PoseVector e = pose - *frame_->previous_pose;
    for (int d = 0; d < kNumPoseDofs; d += 3) {
      c.r.resize(3);
      c.r = s * e.segment<3>(d);
      if (c.sink) {
        c.j.setZero(3, c.n);
        for (int k = 0; k < 3; ++k) c.j(k, d + k) = s;
      }
      c.Add(EnergyTerm::kTemporal, w_temporal * e.segment<3>(d).squaredNorm());
    }
  }
}

double PoseEnergy::Evaluate(const BodyParameters& parameters, ResidualSink* sink,
                            TermCosts* costs) {
  D3P_CHECK(frame_ != nullptr) << "PoseEnergy::Evaluate before SetFrame";
  TermCosts local{};
  TermCosts& out = costs ? *costs : local;
  out.fill(0);
  Context c{sink, &out, num_unknowns(), {}, {}, {}};
  c.point_jacobian.setZero();
  evaluator_.EvaluateKeypoints(parameters);
  AddKeypoints(c);
  if (dense_terms_) AddMask(c);
  AddOrientations(c);
  if (dense_terms_) AddIuv(c);
  AddPriors(c, parameters);
  double total = 0;
  for (double t : out) total += t;
  return total;
}

}  // namespace d3p
