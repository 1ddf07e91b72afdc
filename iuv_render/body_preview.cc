#include "iuv_render/body_preview.h"

#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>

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

Eigen::Vector3f ChartColor(int chart) {
  if (chart <= 0) return Eigen::Vector3f(1, 1, 1);
  // Hues spread by the golden angle, left/right twins in related shades.
  const float hue = std::fmod(0.618034f * static_cast<float>(chart), 1.0f) * 6.0f;
  const float s = 0.65f, v = chart % 2 ? 0.95f : 0.75f;
  const float c = v * s, x = c * (1 - std::abs(std::fmod(hue, 2.0f) - 1)), m = v - c;
  Eigen::Vector3f rgb;
  switch (static_cast<int>(hue)) {
    case 0:
      rgb = {c, x, 0};
      break;
    case 1:
      rgb = {x, c, 0};
      break;
    case 2:
      rgb = {0, c, x};
      break;
    case 3:
      rgb = {0, x, c};
      break;
    case 4:
      rgb = {x, 0, c};
      break;
    default:
      rgb = {c, 0, x};
      break;
  }
  return rgb + Eigen::Vector3f::Constant(m);
}

cv::Mat RenderBodyContactSheet(OffscreenContext* context, const BodyModel& model,
                               const std::vector<PreviewFrame>& frames,
                               const BodyPreviewOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  D3P_REQUIRE(!frames.empty()) << "no frames to preview";
  BodyEvaluator evaluator(model);
  ShadedRenderer renderer(context);
  Camera camera;
  camera.name = "preview";
  camera.width = options.tile_width;
  camera.height = options.tile_height;
  camera.fx = camera.fy = options.focal_px;
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  std::vector<Eigen::Vector3f> colors;
  if (options.chart_colors) {
    for (std::uint8_t c : model.triangle_charts) colors.push_back(ChartColor(c));
  }
  std::map<int, std::vector<cv::Mat>> rows;
  for (const PreviewFrame& f : frames) {
    evaluator.Evaluate(f.parameters);
    const double azimuth = f.azimuth_deg * std::numbers::pi / 180;
    Eigen::Vector3d target = evaluator.Joint(0);
    target.z() = 0.85;
    const Eigen::Vector3d centre = target +
                                   Eigen::Vector3d(options.distance_m * std::cos(azimuth),
                                                   options.distance_m * std::sin(azimuth), 0) +
                                   Eigen::Vector3d(0, 0, options.height_m - target.z());
    camera.cam_from_world = CamFromWorldLookingAt(centre, target);
    cv::Mat tile =
        renderer.Render(camera, evaluator.vertices(), model.triangles, colors, options.shading);
    if (f.overlay) f.overlay(tile, camera);
    if (!f.label.empty())
      cv::putText(tile, f.label, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {40, 40, 40}, 1,
                  cv::LINE_AA);
    rows[f.row].push_back(tile);
  }
  size_t widest = 0;
  for (const auto& [r, tiles] : rows) widest = std::max(widest, tiles.size());
  std::vector<cv::Mat> lines;
  for (auto& [r, tiles] : rows) {
    while (tiles.size() < widest)
      tiles.push_back(
          cv::Mat(options.tile_height, options.tile_width, CV_8UC3, cv::Scalar(255, 255, 255)));
    cv::Mat line;
    cv::hconcat(tiles, line);
    lines.push_back(line);
  }
  cv::Mat sheet;
  cv::vconcat(lines, sheet);
  return sheet;
}

}  // namespace d3p
