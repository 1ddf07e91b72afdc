#pragma once

// Contact sheets of a body model: one shaded tile per frame (shape, pose,
// camera heading), laid out in rows, each seen by a camera that follows the
// pelvis at a fixed distance and height. For looking at shapes, retargeted
// motion and charts, and for the pictures in docs/images.

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "iuv_render/shaded_renderer.h"

namespace d3p {

struct BodyPreviewOptions {
  int tile_width = 260;  // pixels
  int tile_height = 400;
  double focal_px = 380;
  double distance_m = 2.8;    // horizontal distance from the pelvis
  double height_m = 1.1;      // camera height above the floor
  bool chart_colors = false;  // colour each triangle by its DensePose chart
  ShadedRenderOptions shading;

  bool Check(std::string* why) const;
};

struct PreviewFrame {
  BodyParameters parameters;
  double azimuth_deg =
      45;       // camera heading around the body, 0 = in front (+x), 90 = from the subject's left
  int row = 0;  // frames with the same row sit side by side, rows top to bottom
  std::string label;  // written in the tile's corner when not empty
  // Draws on the rendered tile (e.g. a tape path projected by the tile's camera).
  std::function<void(cv::Mat& tile, const Camera& camera)> overlay;
};

// A distinct colour per chart (index 0..24), RGB in [0, 1].
Eigen::Vector3f ChartColor(int chart);

// Renders the frames into one BGR image; rows are padded to the widest.
cv::Mat RenderBodyContactSheet(OffscreenContext* context, const BodyModel& model,
                               const std::vector<PreviewFrame>& frames,
                               const BodyPreviewOptions& options = {});

}  // namespace d3p
