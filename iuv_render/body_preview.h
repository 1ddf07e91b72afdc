#pragma once

// Contact sheets of a skinned body in a sequence of poses: one shaded tile per
// pose, side by side, each seen by a camera that follows the pelvis at a fixed
// heading, distance and height. For looking at retargeted motion and at shapes.

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "body/skinning.h"
#include "iuv_render/shaded_renderer.h"

namespace d3p {

struct BodyPreviewOptions {
  int tile_width = 260;            // pixels
  int tile_height = 400;
  double focal_px = 380;
  double azimuth_deg = 45;         // camera heading around the body, 0 = in front (+x)
  double distance_m = 3.5;         // horizontal distance from the pelvis
  double height_m = 1.3;           // camera height above the floor
  ShadedRenderOptions shading;

  bool Check(std::string* why) const;
};

struct PosedBodyView {
  const Skeleton* skeleton = nullptr;
  const SkeletonRest* rest = nullptr;
  const SkinnedMesh* mesh = nullptr;
  const std::vector<std::array<int, 3>>* triangles = nullptr;
};

// Renders `poses` (α = β = 0) into one BGR image of poses.size() tiles.
cv::Mat RenderBodyContactSheet(OffscreenContext* context, const PosedBodyView& body,
                               const std::vector<PoseVector>& poses, const BodyPreviewOptions& options = {});

}  // namespace d3p
