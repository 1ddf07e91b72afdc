#include "iuv_render/body_preview.h"

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace d3p {

bool BodyPreviewOptions::Check(std::string* why) const {
  if (tile_width < 16 || tile_height < 16 || tile_width > 4096 || tile_height > 4096) {
    if (why) *why = "tiles must be 16-4096 pixels wide and high";
    return false;
  }
  if (!(focal_px > 0) || !(distance_m > 0)) {
    if (why) *why = "focal_px and distance_m must be positive";
    return false;
  }
  return shading.Check(why);
}

cv::Mat RenderBodyContactSheet(OffscreenContext* context, const PosedBodyView& body,
                               const std::vector<PoseVector>& poses, const BodyPreviewOptions& options) {
  std::string why;
  D3P_CHECK(options.Check(&why)) << why;
  D3P_CHECK(body.skeleton && body.rest && body.mesh && body.triangles) << "incomplete body view";
  D3P_CHECK(!poses.empty()) << "no poses to preview";
  SkinningEvaluator evaluator(*body.skeleton, *body.rest, *body.mesh);
  ShadedRenderer renderer(context);
  Camera camera;
  camera.name = "preview";
  camera.width = options.tile_width;
  camera.height = options.tile_height;
  camera.fx = camera.fy = options.focal_px;
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  const double azimuth = options.azimuth_deg * std::numbers::pi / 180;
  std::vector<cv::Mat> tiles;
  for (const PoseVector& pose : poses) {
    evaluator.Evaluate(pose, BoneScaleVector::Zero(), ShapeOffsetVector::Zero());
    Eigen::Vector3d target = evaluator.kinematics().JointPosition(0);
    target.z() = 0.85;
    const Eigen::Vector3d centre =
        target + Eigen::Vector3d(options.distance_m * std::cos(azimuth), options.distance_m * std::sin(azimuth), 0) +
        Eigen::Vector3d(0, 0, options.height_m - target.z());
    camera.cam_from_world = CamFromWorldLookingAt(centre, target);
    tiles.push_back(renderer.Render(camera, evaluator.vertices(), *body.triangles, {}, options.shading));
  }
  cv::Mat sheet;
  cv::hconcat(tiles, sheet);
  return sheet;
}

}  // namespace d3p
