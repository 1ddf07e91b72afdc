#include "iuv_render/cpu_label_raster.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace d3p {
namespace {

constexpr int kSubpixelBits = 8;
constexpr std::int64_t kOne = std::int64_t{1} << kSubpixelBits;
// Beyond this many pixels from the origin the edge functions could overflow 64 bits.
constexpr double kMaxPixel = double(std::int64_t{1} << 21);

std::int64_t CeilDiv(std::int64_t v) { return -((-v) >> kSubpixelBits); }
std::int64_t FloorDiv(std::int64_t v) { return v >> kSubpixelBits; }

// A camera-frame vector a dotted with the pixel ray, as an affine function of (x, y).
void RayDotCoefficients(const Eigen::Vector3d& a, const Camera& c, double out[3]) {
  out[0] = a.x() / c.fx;
  out[1] = a.y() / c.fy;
  out[2] = a.z() - a.x() * c.cx / c.fx - a.y() * c.cy / c.fy;
}

// The tie rule: of an edge shared by two triangles (traversed in opposite
// directions), exactly one owns its points.
bool OwnsEdge(std::int64_t dx, std::int64_t dy) { return dy > 0 || (dy == 0 && dx < 0); }

}  // namespace

CpuRasterStats CpuLabelRaster::Rasterize(const Camera& camera,
                                         const std::vector<Eigen::Vector3d>& vertices,
                                         const std::vector<std::array<int, 3>>& triangles,
                                         double near_m, double far_m, bool cull_back_faces,
                                         cv::Mat* face, cv::Mat* depth, cv::Mat* weights) {
  const int w = camera.width, h = camera.height;
  D3P_REQUIRE(w > 0 && h > 0 && near_m > 0 && far_m > near_m)
      << "CPU raster: image " << w << "x" << h << ", depth range " << near_m << ".." << far_m;
  CpuRasterStats stats;
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  camera_points_.resize(vertices.size());
  fixed_.resize(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d p = r * vertices[i] + camera.cam_from_world.translation;
    camera_points_[i] = p;
    const double x = camera.fx * p.x() / p.z() + camera.cx,
                 y = camera.fy * p.y() / p.z() + camera.cy;
    const bool representable = p.z() > 0 && std::abs(x) < kMaxPixel && std::abs(y) < kMaxPixel;
    // Unrepresentable points are marked by INT64_MIN and their faces skipped.
    fixed_[i] = representable
                    ? std::array<std::int64_t, 2>{std::llround(x * kOne), std::llround(y * kOne)}
                    : std::array<std::int64_t, 2>{INT64_MIN, INT64_MIN};
  }
  planes_.resize(triangles.size());
  face->create(h, w, CV_32S);
  face->setTo(0);
  inverse_depth_.create(h, w, CV_32F);
  inverse_depth_.setTo(static_cast<float>(1.0 / far_m));
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> tri = triangles[t];
    const Eigen::Vector3d &p0 = camera_points_[tri[0]], &p1 = camera_points_[tri[1]],
                          &p2 = camera_points_[tri[2]];
    if (p0.z() > far_m && p1.z() > far_m && p2.z() > far_m) continue;
    if (p0.z() < near_m || p1.z() < near_m || p2.z() < near_m || fixed_[tri[0]][0] == INT64_MIN ||
        fixed_[tri[1]][0] == INT64_MIN || fixed_[tri[2]][0] == INT64_MIN) {
      ++stats.near_skipped;
      continue;
    }
    const auto *a = &fixed_[tri[0]], *b = &fixed_[tri[1]], *c = &fixed_[tri[2]];
    const std::int64_t area =
        ((*b)[0] - (*a)[0]) * ((*c)[1] - (*a)[1]) - ((*b)[1] - (*a)[1]) * ((*c)[0] - (*a)[0]);
    if (area == 0) continue;
    // In the image (y down) a face turned toward the camera winds clockwise: negative area.
    if (cull_back_faces && area > 0) continue;
    if (area < 0) std::swap(b, c);  // edge functions below expect positive area
    const std::int64_t x_lo =
        std::max<std::int64_t>(0, CeilDiv(std::min({(*a)[0], (*b)[0], (*c)[0]})));
    const std::int64_t x_hi =
        std::min<std::int64_t>(w - 1, FloorDiv(std::max({(*a)[0], (*b)[0], (*c)[0]})));
    const std::int64_t y_lo =
        std::max<std::int64_t>(0, CeilDiv(std::min({(*a)[1], (*b)[1], (*c)[1]})));
    const std::int64_t y_hi =
        std::min<std::int64_t>(h - 1, FloorDiv(std::max({(*a)[1], (*b)[1], (*c)[1]})));
    if (x_lo > x_hi || y_lo > y_hi) continue;
    ++stats.front_faces;
    // The face's ray-intersection coefficients (Möller–Trumbore, camera frame).
    FacePlane& plane = planes_[t];
    const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0, s = -p0;
    RayDotCoefficients(e2.cross(e1), camera, plane.det);
    RayDotCoefficients(e2.cross(s), camera, plane.u);
    RayDotCoefficients(s.cross(e1), camera, plane.v);
    plane.t_num = e2.dot(s.cross(e1));
    // 1/z = det / t_num, affine in the image.
    const float iz_x = static_cast<float>(plane.det[0] / plane.t_num),
                iz_y = static_cast<float>(plane.det[1] / plane.t_num),
                iz_c = static_cast<float>(plane.det[2] / plane.t_num);
    // Edge functions E = (q − p) × (pixel − p) for the edges a→b, b→c, c→a at
    // the box's first pixel centre, and their steps per pixel.
    const std::array<const std::array<std::int64_t, 2>*, 4> loop = {a, b, c, a};
    std::int64_t e_row[3], step_x[3], step_y[3];
    for (int k = 0; k < 3; ++k) {
      const auto &p = *loop[k], &q = *loop[k + 1];
      const std::int64_t dx = q[0] - p[0], dy = q[1] - p[1];
      // Pixels exactly on an edge count only for its owner: E ≥ 0 becomes E − 1 ≥ 0 elsewhere.
      e_row[k] = dx * (y_lo * kOne - p[1]) - dy * (x_lo * kOne - p[0]) - (OwnsEdge(dx, dy) ? 0 : 1);
      step_x[k] = -dy * kOne;
      step_y[k] = dx * kOne;
    }
    const int face_id = static_cast<int>(t) + 1;
    for (std::int64_t y = y_lo; y <= y_hi; ++y) {
      std::int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
      int* face_row = face->ptr<int>(static_cast<int>(y));
      float* z_row = inverse_depth_.ptr<float>(static_cast<int>(y));
      const float iz_row = iz_y * static_cast<float>(y) + iz_c;
      for (std::int64_t x = x_lo; x <= x_hi; ++x) {
        if ((e0 | e1 | e2) >= 0) {
          const float iz = iz_x * static_cast<float>(x) + iz_row;
          if (iz > z_row[x]) {
            z_row[x] = iz;
            face_row[x] = face_id;
          }
        }
        e0 += step_x[0];
        e1 += step_x[1];
        e2 += step_x[2];
      }
      e_row[0] += step_y[0];
      e_row[1] += step_y[1];
      e_row[2] += step_y[2];
    }
  }
  // Each covered pixel's ray against its face, once.
  depth->create(h, w, CV_32F);
  weights->create(h, w, CV_32FC2);
  for (int y = 0; y < h; ++y) {
    const int* face_row = face->ptr<int>(y);
    float* depth_row = depth->ptr<float>(y);
    cv::Vec2f* weight_row = weights->ptr<cv::Vec2f>(y);
    for (int x = 0; x < w; ++x) {
      const int f = face_row[x];
      if (!f) {
        depth_row[x] = 0;
        weight_row[x] = cv::Vec2f(0, 0);
        continue;
      }
      ++stats.covered_pixels;
      const FacePlane& p = planes_[f - 1];
      const double det = p.det[0] * x + p.det[1] * y + p.det[2];
      const double u = (p.u[0] * x + p.u[1] * y + p.u[2]) / det,
                   v = (p.v[0] * x + p.v[1] * y + p.v[2]) / det;
      depth_row[x] = static_cast<float>(p.t_num / det);
      weight_row[x] = cv::Vec2f(static_cast<float>(1 - u - v), static_cast<float>(u));
    }
  }
  return stats;
}

}  // namespace d3p
