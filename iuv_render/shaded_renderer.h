#pragma once

// A minimal shaded mesh renderer on OSMesa, for previews and documentation
// pictures: one mesh, a pinhole camera (distortion ignored; label_renderer.h
// handles real lenses), Lambert shading with a light at the camera,
// optional per-triangle colours, smooth (vertex normals) or flat shading. Pixels follow d3p's
// convention: the centre of the top-left pixel is (0, 0), so a vertex projecting to (u, v) lands in
// pixel (round(u), round(v)).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "iuv_render/offscreen_context.h"

namespace d3p {

struct ShadedRenderOptions {
  Eigen::Vector3f color{0.80f, 0.68f, 0.60f};  // RGB in [0, 1] where no per-triangle colour
  Eigen::Vector3f background{1.0f, 1.0f, 1.0f};
  float ambient = 0.25f;                // share of light that does not depend on the normal
  bool smooth = true;                   // interpolated vertex normals; false: flat, faceted
  double near_m = 0.05, far_m = 100.0;  // depth range (metres)

  bool Check(std::string* why) const;
};

class ShadedRenderer {
 public:
  // Uses (does not own) `context`, which must outlive the renderer.
  explicit ShadedRenderer(OffscreenContext* context);
  ~ShadedRenderer();
  ShadedRenderer(const ShadedRenderer&) = delete;
  ShadedRenderer& operator=(const ShadedRenderer&) = delete;

  // Renders at the camera's image size; returns an 8-bit BGR image (OpenCV order).
  // `triangle_colors` is empty or one RGB colour per triangle.
  cv::Mat Render(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                 const std::vector<std::array<int, 3>>& triangles,
                 const std::vector<Eigen::Vector3f>& triangle_colors = {},
                 const ShadedRenderOptions& options = {});

 private:
  OffscreenContext* context_;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0;
  std::vector<float> interleaved_;  // per corner: position (3), colour (3), normal (3)
  std::vector<Eigen::Vector3f> normals_;
};

// The 4×4 OpenGL projection matching a pinhole camera's fx, fy, cx, cy and
// d3p's pixel convention, for camera-frame points (x right, y down, z forward).
Eigen::Matrix4f GlProjection(const Camera& camera, double near_m, double far_m);

// Sets the current `program`'s mat4 uniforms `cam_from_world` and
// `projection` (GlProjection) for the camera.
void SetCameraUniforms(unsigned program, const Camera& camera, double near_m, double far_m);

}  // namespace d3p
