#pragma once

// Exact per-pixel labels of a body for a calibrated camera, rendered headless
// (LabelBackend: the CPU raster of cpu_label_raster.h, or OSMesa in one pass
// into several targets; no antialiasing, no blending, integer targets never
// interpolated): face id, perspective-correct barycentric coordinates and
// camera depth per pixel centre. Chart index and mask follow from the face
// id, and U, V from the face's corner UVs blended by the barycentric
// weights, on the CPU, so they are exact by construction.
//
// Real lenses: a camera with distortion is rendered as a pinhole camera with
// the same pose whose image covers the undistorted view, `oversample` times
// finer, and every output pixel takes the label of the nearest pinhole pixel
// along its own viewing ray (UnprojectPixel), which never mixes two faces or
// charts. Pixels follow d3p's convention (centre of the top-left pixel at 0, 0).

#include <Eigen/Core>
#include <array>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "core/camera.h"
#include "iuv_render/cpu_label_raster.h"
#include "iuv_render/offscreen_context.h"

namespace d3p {

// Who rasterises. Both give the same labels (tests hold each to the same
// independent truth); the CPU raster is several times faster for a dense body
// mesh because llvmpipe's cost is per triangle (docs/labels.md, bench_labels).
enum class LabelBackend { kCpu, kOsMesa };

struct LabelRenderOptions {
  LabelBackend backend = LabelBackend::kCpu;
  double near_m = 0.05, far_m = 50.0;  // depth range (metres)
  int oversample = 2;  // distorted cameras: pinhole pixels per output pixel, per axis
  bool cull_back_faces =
      true;  // for closed meshes with outward (counter-clockwise) faces, as body models are

  bool Check(std::string* why) const;
};

struct LabelImages {
  cv::Mat face;         // CV_32S: triangle index + 1, 0 = background
  cv::Mat chart;        // CV_8U: DensePose chart 1..24, 0 = background
  cv::Mat uv;           // CV_32FC2: (u, v) in [0, 1] within the chart, 0 on the background
  cv::Mat depth;        // CV_32F: camera z in metres, 0 on the background
  cv::Mat barycentric;  // CV_32FC3: weights of the face's three corners
  cv::Mat mask;         // CV_8U: 255 on the body, 0 elsewhere
};

class LabelRenderer {
 public:
  // Uses (does not own) `context`, which must outlive the renderer; it may be
  // null when only the CPU backend is used.
  explicit LabelRenderer(OffscreenContext* context);
  ~LabelRenderer();
  LabelRenderer(const LabelRenderer&) = delete;
  LabelRenderer& operator=(const LabelRenderer&) = delete;

  // Labels of `model`'s mesh with posed world `vertices` seen by `camera`.
  LabelImages Render(const Camera& camera, const BodyModel& model,
                     const std::vector<Eigen::Vector3d>& vertices,
                     const LabelRenderOptions& options = {});
  // The same into `out`, reusing its buffers when they have the size (frame
  // after frame this saves the page faults of fresh images).
  void Render(const Camera& camera, const BodyModel& model,
              const std::vector<Eigen::Vector3d>& vertices, const LabelRenderOptions& options,
              LabelImages* out);

 private:
  struct Targets;
  struct Remap;
  // Rasterises a pinhole camera with the chosen backend into face_, depth_, weights_.
  void Rasterize(const Camera& pinhole, const BodyModel& model,
                 const std::vector<Eigen::Vector3d>& vertices, const LabelRenderOptions& options);
  // The w × h labels from the raster: output pixel i takes raster pixel
  // (*source)[i] (−1: background), or pixel i itself when source is null.
  void DeriveLabels(const BodyModel& model, const std::vector<int>* source, int w, int h,
                    LabelImages* out) const;
  // The OpenGL pass into the targets, read back into face_, depth_, weights_ (bottom row first).
  void DrawWithOpenGl(const Camera& pinhole, const BodyModel& model,
                      const std::vector<Eigen::Vector3d>& vertices,
                      const LabelRenderOptions& options);
  const Remap& RemapFor(const Camera& camera, const LabelRenderOptions& options);

  OffscreenContext* context_;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0, ibo_ = 0;
  unsigned textures_[2] = {0, 0};  // buffer textures over vbo_ (positions) and ibo_ (corners)
  std::unique_ptr<Targets> targets_;
  std::vector<float> positions_;  // xyz1 per vertex
  // The triangles now in ibo_, by value: a model at a freed one's address, or
  // triangles edited in place, must not draw the old indices.
  std::vector<std::array<int, 3>> indexed_triangles_;
  CpuLabelRaster cpu_raster_;
  cv::Mat face_, depth_, weights_;  // raster output before labels are derived
  bool raster_bottom_up_ = false;   // OpenGL's rows: bottom first
  // The undistorted pinhole view of each lens (intrinsics, distortion and
  // oversampling: all the key holds; the pose comes with each call).
  std::map<std::string, std::unique_ptr<Remap>> remaps_;
};

// The surface point (world) under a labelled pixel: the face's corners
// blended by the pixel's barycentric coordinates. For tests and consumers.
Eigen::Vector3d LabelSurfacePoint(const LabelImages& labels, const BodyModel& model,
                                  const std::vector<Eigen::Vector3d>& vertices, int x, int y);

}  // namespace d3p
