#include "simulation/cpu_raster.h"

#include <algorithm>
#include <cmath>

namespace d3p::simulation {

CpuRaster RasterizeOnCpu(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                         const std::vector<std::array<int, 3>>& triangles) {
  CpuRaster out;
  out.face = cv::Mat::zeros(camera.height, camera.width, CV_32S);
  out.depth = cv::Mat::zeros(camera.height, camera.width, CV_32F);
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  std::vector<Eigen::Vector2d> pixel(vertices.size());
  std::vector<double> z(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d c = r * vertices[i] + camera.cam_from_world.translation;
    z[i] = c.z();
    pixel[i] = ProjectCameraPoint(camera, c);
  }
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    if (z[tri[0]] <= 0 || z[tri[1]] <= 0 || z[tri[2]] <= 0) continue;
    const Eigen::Vector2d &p0 = pixel[tri[0]], &p1 = pixel[tri[1]], &p2 = pixel[tri[2]];
    const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
    if (area == 0) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.x(), p1.x(), p2.x()})))),
              x1 = std::min(camera.width - 1,
                            static_cast<int>(std::floor(std::max({p0.x(), p1.x(), p2.x()})))),
              y0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.y(), p1.y(), p2.y()})))),
              y1 = std::min(camera.height - 1,
                            static_cast<int>(std::floor(std::max({p0.y(), p1.y(), p2.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        // Barycentric weights in the image.
        const double w0 = ((p1.x() - x) * (p2.y() - y) - (p1.y() - y) * (p2.x() - x)) / area;
        const double w1 = ((p2.x() - x) * (p0.y() - y) - (p2.y() - y) * (p0.x() - x)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        // Perspective-correct depth: 1/z is affine in the image.
        const float depth =
            static_cast<float>(1.0 / (w0 / z[tri[0]] + w1 / z[tri[1]] + w2 / z[tri[2]]));
        float& d = out.depth.at<float>(y, x);
        if (d == 0 || depth < d) {
          d = depth;
          out.face.at<int>(y, x) = static_cast<int>(t) + 1;
        }
      }
    }
  }
  return out;
}

}  // namespace d3p::simulation
