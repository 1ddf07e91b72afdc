#include "simulation/studio.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "body/body_evaluator.h"
#include "body/bvh.h"
#include "body/bvh_retarget.h"
#include "core/error.h"
#include "core/rigid3.h"

namespace d3p::simulation {

std::vector<Camera> StudioCameras(const StudioOptions& options) {
  D3P_REQUIRE(options.num_cameras >= 2) << "studio with " << options.num_cameras << " cameras";
  std::mt19937 rng(options.seed);
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  const double radius = options.room_m / std::sqrt(2.0);
  std::vector<Camera> cameras;
  for (int i = 0; i < options.num_cameras; ++i) {
    const double angle = std::numbers::pi / 4 + 2 * std::numbers::pi * i / options.num_cameras;
    Camera c;
    c.name = "cam" + std::to_string(i);
    c.width = options.width;
    c.height = options.height;
    c.fx = options.focal_px * (1 + uniform(-0.03, 0.03));
    c.fy = c.fx * (1 + uniform(-0.002, 0.002));
    c.cx = 0.5 * (options.width - 1) + uniform(-15, 15);
    c.cy = 0.5 * (options.height - 1) + uniform(-15, 15);
    Eigen::VectorXd k(5);
    k << -0.18 + uniform(-0.03, 0.03), 0.06 + uniform(-0.02, 0.02), uniform(-5e-4, 5e-4),
        uniform(-5e-4, 5e-4), -0.01;
    c.SetDistortion(k);
    const Eigen::Vector3d centre(radius * std::cos(angle), radius * std::sin(angle),
                                 options.camera_height_m);
    c.cam_from_world =
        CamFromWorldLookingAt(centre, Eigen::Vector3d(0, 0, options.look_at_height_m));
    cameras.push_back(c);
  }
  return cameras;
}

std::vector<Skeleton18> WalkingFigure(int frames, double frame_rate, double phase, double court_m) {
  const double a = 0.35 * court_m, b = 0.25 * court_m;  // the path's semi-axes
  const double omega = 1.0 / (0.5 * (a + b));           // ≈ 1 m/s along it
  std::vector<Skeleton18> out;
  for (int f = 0; f < frames; ++f) {
    const double t = f / frame_rate, s = omega * t + phase;
    const Eigen::Vector3d root(a * std::cos(s), b * std::sin(s), 0);
    const double heading = std::atan2(b * std::cos(s), -a * std::sin(s));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const double gait = 2 * std::numbers::pi * 1.0 * t + phase;  // one stride a second
    const double bob = 0.02 * std::cos(2 * gait);
    // Body frame: x forward, y left, z up.
    Skeleton18 local;
    auto limb = [](const Eigen::Vector3d& from, double length, double swing, double side) {
      return Eigen::Vector3d(
          from + length * Eigen::Vector3d(std::sin(swing), side, -std::cos(swing)).normalized());
    };
    for (int left = 0; left < 2; ++left) {
      const double y = left ? 1 : -1, sign = left ? 1 : -1;
      const double hip_swing = 0.35 * sign * std::sin(gait);
      const double knee =
          0.35 * std::max(0.0, std::sin(gait + (left ? 0 : std::numbers::pi) + 1.2));
      const Eigen::Vector3d hip(0, 0.09 * y, 0.92 + bob);
      const Eigen::Vector3d knee_point = limb(hip, 0.44, hip_swing, 0);
      const Eigen::Vector3d ankle = limb(knee_point, 0.43, hip_swing - knee, 0);
      const double arm_swing = -0.3 * sign * std::sin(gait);
      const Eigen::Vector3d shoulder(0, 0.19 * y, 1.45 + bob);
      const Eigen::Vector3d elbow = limb(shoulder, 0.29, arm_swing, 0.12 * y);
      const Eigen::Vector3d wrist = limb(elbow, 0.26, arm_swing + 0.4, 0.08 * y);
      local[left ? 11 : 8] = hip;
      local[left ? 12 : 9] = knee_point;
      local[left ? 13 : 10] = ankle;
      local[left ? 5 : 2] = shoulder;
      local[left ? 6 : 3] = elbow;
      local[left ? 7 : 4] = wrist;
      local[left ? 15 : 14] = Eigen::Vector3d(0.08, 0.033 * y, 1.66 + bob);
      local[left ? 17 : 16] = Eigen::Vector3d(0.0, 0.075 * y, 1.64 + bob);
    }
    local[0] = Eigen::Vector3d(0.10, 0, 1.62 + bob);
    local[1] = Eigen::Vector3d(0, 0, 1.50 + bob);
    Skeleton18 world;
    for (int k = 0; k < kNumKeypoints; ++k) world[k] = R * local[k] + root;
    out.push_back(world);
  }
  return out;
}

BodyMotion BodyModelPoses(const BodyModel& model, const BodyParameters& shape,
                          const std::filesystem::path& bvh, int frames, int step) {
  const BvhMotion motion = ReadBvh(bvh);
  const std::optional<BvhJointMap> map = JointMapForSkeleton(motion);
  D3P_REQUIRE(map.has_value()) << bvh.string() << ": unknown BVH skeleton";
  BvhRetargetOptions options;
  options.frame_step = step;
  options.max_frames = frames;
  const RetargetedMotion retargeted =
      RetargetBvh(motion, *map, Skeleton::Default(), model.rest, options);
  BodyEvaluator evaluator(model);
  BodyMotion out;
  Eigen::Vector2d low = Eigen::Vector2d::Constant(1e300), high = -low;
  for (const PoseVector& pose : retargeted.poses) {
    BodyParameters parameters = shape;
    parameters.pose = Skeleton::Default().Clamp(pose);
    evaluator.EvaluateKeypoints(parameters);
    Skeleton18 s;
    for (int k = 0; k < kNumKeypoints; ++k) s[k] = evaluator.keypoints()[k];
    low = low.cwiseMin(s[1].head<2>());
    high = high.cwiseMax(s[1].head<2>());
    out.poses.push_back(parameters.pose);
    out.keypoints.push_back(s);
  }
  // The path's box centred on the court (the root translation is in world).
  const Eigen::Vector3d shift(-0.5 * (low.x() + high.x()), -0.5 * (low.y() + high.y()), 0);
  for (Skeleton18& s : out.keypoints) {
    for (Eigen::Vector3d& p : s) p += shift;
  }
  for (PoseVector& p : out.poses) p.head<3>() += shift;
  return out;
}

std::vector<Skeleton18> BodyModelMotion(const BodyModel& model, const std::filesystem::path& bvh,
                                        int frames, int step) {
  return BodyModelPoses(model, BodyParameters{}, bvh, frames, step).keypoints;
}

std::vector<FrameDetections> SimulateDetections(const std::vector<Camera>& cameras,
                                                const std::vector<std::vector<Skeleton18>>& people,
                                                const DetectionNoiseOptions& noise,
                                                DetectionTruth* truth) {
  D3P_REQUIRE(!people.empty()) << "no people to detect";
  const size_t frames = people[0].size();
  for (const auto& p : people)
    D3P_REQUIRE(p.size() == frames)
        << "trajectories of " << p.size() << " and " << frames << " frames";
  std::mt19937 rng(noise.seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const int num_views = static_cast<int>(cameras.size());
  if (truth) {
    truth->outliers.assign(frames, std::vector<std::uint32_t>(num_views, 0));
    truth->swapped.assign(frames, std::vector<unsigned char>(num_views, 0));
    truth->subject.assign(frames, std::vector<int>(num_views, -1));
  }
  std::vector<FrameDetections> out(frames);
  for (size_t f = 0; f < frames; ++f) {
    out[f].frame = static_cast<int64_t>(f);
    out[f].views.resize(num_views);
    for (int v = 0; v < num_views; ++v) {
      const Camera& camera = cameras[v];
      std::vector<Keypoints18> detected;
      int subject = -1;
      for (size_t p = 0; p < people.size(); ++p) {
        Keypoints18 k{};
        int seen = 0;
        for (int j = 0; j < kNumKeypoints; ++j) {
          const Eigen::Vector3d& x = people[p][f][j];
          if (!IsInFront(camera, x, 0.1)) continue;
          Eigen::Vector2d u = ProjectWorldPoint(camera, x);
          if (u.x() < 0 || u.y() < 0 || u.x() > camera.width - 1 || u.y() > camera.height - 1)
            continue;
          if (unit(rng) < noise.miss_rate) continue;
          u += noise.sigma_px * Eigen::Vector2d(gauss(rng), gauss(rng));
          if (unit(rng) < noise.outlier_rate) {
            const double angle = 2 * std::numbers::pi * unit(rng);
            u +=
                (noise.outlier_min_px + (noise.outlier_max_px - noise.outlier_min_px) * unit(rng)) *
                Eigen::Vector2d(std::cos(angle), std::sin(angle));
            if (p == 0 && truth) truth->outliers[f][v] |= std::uint32_t{1} << j;
          }
          k[j] = {u.x(), u.y(), 0.6 + 0.4 * unit(rng)};
          ++seen;
        }
        if (p == 0 && v == noise.swap_view && unit(rng) < noise.swap_rate) {
          const unsigned char groups =
              unit(rng) < 0.5 ? (kSwapArms | kSwapLegs | kSwapFace) : kSwapLegs;
          k = SwapLeftRight(k, groups);
          if (truth) {
            truth->swapped[f][v] = groups;
            // The outlier bits follow their keypoints.
            std::uint32_t moved = 0;
            for (int j = 0; j < kNumKeypoints; ++j)
              moved |= ((truth->outliers[f][v] >> SwappedKeypoint(j, groups)) & 1u) << j;
            truth->outliers[f][v] = moved;
          }
        }
        if (seen == 0) continue;
        if (p == 0) subject = static_cast<int>(detected.size());
        detected.push_back(k);
      }
      // A person seen in this view only: the subject's figure moved and scaled in the image.
      if (noise.spurious_rate > 0 && unit(rng) < noise.spurious_rate && subject >= 0) {
        const Keypoints18& base = detected[subject];
        const double angle = 2 * std::numbers::pi * unit(rng), shift = 150 + 250 * unit(rng),
                     scale = 0.7 + 0.5 * unit(rng);
        const Eigen::Vector2d centre(base[1].x, base[1].y),
            offset = shift * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        Keypoints18 fake = base;
        for (Keypoint2D& q : fake) {
          if (q.confidence <= 0) continue;
          const Eigen::Vector2d u = centre + offset + scale * (Eigen::Vector2d(q.x, q.y) - centre);
          q.x = u.x();
          q.y = u.y();
        }
        const size_t at =
            static_cast<size_t>(unit(rng) * static_cast<double>(detected.size() + 1)) %
            (detected.size() + 1);
        detected.insert(detected.begin() + static_cast<std::ptrdiff_t>(at), fake);
        if (static_cast<int>(at) <= subject) ++subject;
      }
      if (truth) truth->subject[f][v] = subject;
      out[f].views[v] = std::move(detected);
    }
  }
  return out;
}

}  // namespace d3p::simulation
