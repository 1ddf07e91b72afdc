#include "iuv_render/label_fields.h"

#include <cmath>
#include <cstring>

#include "core/error.h"

namespace d3p {
namespace {

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp(d.dot(p - a) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

// Limbs of each chart under kCharts (LimbKeypoints() order, docs/body_model.md).
const std::vector<int>& ChartLimbs(int chart) {
  static const std::array<std::vector<int>, kNumCharts + 1> table = [] {
    std::array<std::vector<int>, kNumCharts + 1> t;
    t[kChartTorsoBack] = t[kChartTorsoFront] = {0, 3, 6, 9};
    t[kChartHeadRight] = t[kChartHeadLeft] = {12, 13, 14, 15, 16};
    t[kChartRightUpperArmFront] = t[kChartRightUpperArmBack] = {1};
    t[kChartRightLowerArmFront] = t[kChartRightLowerArmBack] = {2};
    t[kChartLeftUpperArmFront] = t[kChartLeftUpperArmBack] = {4};
    t[kChartLeftLowerArmFront] = t[kChartLeftLowerArmBack] = {5};
    t[kChartRightUpperLegBack] = t[kChartRightUpperLegFront] = {7};
    t[kChartRightLowerLegBack] = t[kChartRightLowerLegFront] = {8};
    t[kChartLeftUpperLegBack] = t[kChartLeftUpperLegFront] = {10};
    t[kChartLeftLowerLegBack] = t[kChartLeftLowerLegFront] = {11};
    return t;  // hands and feet: no limb
  }();
  return table[chart];
}

}  // namespace

bool PofOptions::Check(std::string* why) const {
  for (double r : radius_m) {
    if (!(r > 0) || !std::isfinite(r)) {
      if (why) *why = "POF radii must be positive";
      return false;
    }
  }
  return true;
}

cv::Mat PofLimbIndex(const LabelImages& labels, const BodyModel& model,
                     const std::vector<Eigen::Vector3d>& vertices,
                     const std::array<Eigen::Vector3d, kNumKeypoints>& kp,
                     const PofOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  cv::Mat index(labels.face.size(), CV_8S, cv::Scalar(-1));
  static std::vector<int> all_limbs = [] {
    std::vector<int> a(kNumLimbs);
    for (int l = 0; l < kNumLimbs; ++l) a[l] = l;
    return a;
  }();
  for (int y = 0; y < index.rows; ++y) {
    for (int x = 0; x < index.cols; ++x) {
      if (!labels.face.at<int>(y, x)) continue;
      const Eigen::Vector3d p = LabelSurfacePoint(labels, model, vertices, x, y);
      const std::vector<int>& candidates = options.region == PofRegion::kCharts
                                               ? ChartLimbs(labels.chart.at<std::uint8_t>(y, x))
                                               : all_limbs;
      int best = -1;
      double best_d = 1e300;
      for (int l : candidates) {
        const double d = SegmentDistance(p, kp[LimbKeypoints()[l][0]], kp[LimbKeypoints()[l][1]]);
        if (options.region == PofRegion::kRadius && d > options.radius_m[l]) continue;
        if (d < best_d) {
          best_d = d;
          best = l;
        }
      }
      index.at<std::int8_t>(y, x) = static_cast<std::int8_t>(best);
    }
  }
  return index;
}

std::array<Eigen::Vector3f, kNumLimbs> LimbDirectionsInCamera(
    const Camera& camera, const std::array<Eigen::Vector3d, kNumLimbs>& directions_world) {
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  std::array<Eigen::Vector3f, kNumLimbs> cam;
  for (int l = 0; l < kNumLimbs; ++l) cam[l] = (r * directions_world[l]).cast<float>();
  return cam;
}

template <typename T>
void PofFieldRow(const cv::Mat& limb_index, int y,
                 const std::array<Eigen::Vector3f, kNumLimbs>& directions_cam, T* row) {
  const std::int8_t* limbs = limb_index.ptr<std::int8_t>(y);
  for (int x = 0; x < limb_index.cols; ++x) {
    const int l = limbs[x];
    if (l < 0) continue;
    for (int c = 0; c < 3; ++c) row[3 * kNumLimbs * x + 3 * l + c] = T(directions_cam[l][c]);
  }
}
template void PofFieldRow<float>(const cv::Mat&, int, const std::array<Eigen::Vector3f, kNumLimbs>&,
                                 float*);
template void PofFieldRow<cv::float16_t>(const cv::Mat&, int,
                                         const std::array<Eigen::Vector3f, kNumLimbs>&,
                                         cv::float16_t*);

void PofField(const cv::Mat& limb_index, const Camera& camera,
              const std::array<Eigen::Vector3d, kNumLimbs>& directions_world, cv::Mat* out) {
  const std::array<Eigen::Vector3f, kNumLimbs> cam =
      LimbDirectionsInCamera(camera, directions_world);
  out->create(limb_index.size(), CV_32FC(3 * kNumLimbs));
  std::memset(out->data, 0, out->total() * out->elemSize());
  for (int y = 0; y < out->rows; ++y) PofFieldRow(limb_index, y, cam, out->ptr<float>(y));
}

KeypointLabels LabelKeypoints(const Camera& camera, const LabelImages& labels,
                              const BodyModel& model,
                              const std::array<Eigen::Vector3d, kNumKeypoints>& kp,
                              const VisibilityOptions& options) {
  KeypointLabels out;
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  for (int k = 0; k < kNumKeypoints; ++k) {
    const Eigen::Vector3d c = r * kp[k] + camera.cam_from_world.translation;
    out.depth_m[k] = c.z();
    out.pixel[k] = c.z() > 0 ? ProjectCameraPoint(camera, c) : Eigen::Vector2d::Constant(NAN);
    const long x = std::lround(out.pixel[k].x()), y = std::lround(out.pixel[k].y());
    out.in_image[k] = c.z() > 0 && x >= 0 && y >= 0 && x < camera.width && y < camera.height;
    out.visible[k] = false;
    if (!out.in_image[k]) continue;
    const float surface = labels.depth.at<float>(static_cast<int>(y), static_cast<int>(x));
    const double tolerance = model.keypoints[k].vertices.empty() ? options.joint_tolerance_m
                                                                 : options.surface_tolerance_m;
    out.visible[k] = surface == 0 || surface >= c.z() - tolerance;
  }
  return out;
}

template <typename T>
void HeatmapRow(const KeypointLabels& kp, int width, int y, double sigma_px, T* row) {
  const double cutoff = 4 * sigma_px;
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (!(kp.depth_m[k] > 0) || !kp.pixel[k].allFinite()) continue;
    const Eigen::Vector2d& c = kp.pixel[k];
    // The square window of ±4σ around the keypoint.
    if (y < std::floor(c.y() - cutoff) || y > std::ceil(c.y() + cutoff)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(c.x() - cutoff))),
              x1 = std::min(width - 1, static_cast<int>(std::ceil(c.x() + cutoff)));
    for (int x = x0; x <= x1; ++x) {
      const double d2 = (x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y());
      row[kNumKeypoints * x + k] =
          T(static_cast<float>(std::exp(-0.5 * d2 / (sigma_px * sigma_px))));
    }
  }
}
template void HeatmapRow<float>(const KeypointLabels&, int, int, double, float*);
template void HeatmapRow<cv::float16_t>(const KeypointLabels&, int, int, double, cv::float16_t*);

void KeypointHeatmaps(const KeypointLabels& kp, int width, int height, double sigma_px,
                      cv::Mat* out) {
  D3P_REQUIRE(sigma_px > 0) << "heatmap sigma " << sigma_px;
  out->create(height, width, CV_32FC(kNumKeypoints));
  std::memset(out->data, 0, out->total() * out->elemSize());
  for (int y = 0; y < height; ++y) HeatmapRow(kp, width, y, sigma_px, out->ptr<float>(y));
}

}  // namespace d3p
