#include "iuv_render/label_set.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/image_files.h"
#include "core/npy.h"
#include "iuv_render/body_preview.h"  // ChartColor

namespace d3p {
namespace {

// Written last.
std::filesystem::path LabelRecordPath(const std::filesystem::path& dir, const std::string& stem) {
  return dir / (stem + "_labels.json");
}

cv::Mat ToHalf(const cv::Mat& m) {
  cv::Mat h;
  m.convertTo(h, CV_16F);
  return h;
}

}  // namespace

// Each kind's name, in the order LabelKindsList writes them.
constexpr std::pair<const char*, unsigned> kKindNames[] = {
    {"iuv", kLabelIuv},           {"mask", kLabelMask},         {"pof", kLabelPof},
    {"poflimbs", kLabelPofLimbs}, {"heatmaps", kLabelHeatmaps}, {"depth", kLabelDepth},
    {"rgb", kLabelRgb},           {"faceid", kLabelFaceId}};

unsigned ParseLabelKinds(const std::string& list) {
  std::map<std::string, unsigned> names = {{"all", kAllLabels}};
  for (const auto& [name, bit] : kKindNames) names[name] = bit;
  unsigned kinds = 0;
  std::stringstream s(list);
  std::string item;
  while (std::getline(s, item, ',')) {
    const auto it = names.find(item);
    if (it == names.end())
      ThrowInputError(
          "--labels", item,
          "unknown label kind (iuv, mask, pof, poflimbs, heatmaps, depth, rgb, faceid, all)");
    kinds |= it->second;
  }
  if (!kinds) ThrowInputError("--labels", list, "no label kind given");
  return kinds;
}

std::string LabelKindsList(unsigned kinds) {
  std::string list;
  for (const auto& [name, bit] : kKindNames) {
    if (kinds & bit) list.append(list.empty() ? "" : ",").append(name);
  }
  return list;
}

bool LabelSetOptions::Check(std::string* why) const {
  if (!render.Check(why) || !pof.Check(why)) return false;
  if (!shading.atlas.empty() &&
      (shading.atlas.type() != CV_8UC3 || shading.atlas.cols < 6 || shading.atlas.rows < 4)) {
    if (why) *why = "the texture atlas must be an 8-bit colour image of 6 x 4 tiles";
    return false;
  }
  if (!(shading.ambient >= 0 && shading.ambient <= 1)) {
    if (why) *why = "ambient must lie in [0, 1]";
    return false;
  }
  if (!(heatmap_sigma_px > 0 && heatmap_sigma_px < 100)) {
    if (why) *why = "heatmap sigma must be in (0, 100) pixels";
    return false;
  }
  return true;
}

Eigen::Vector3f SampleAtlas(const cv::Mat& atlas, int chart, float u, float v) {
  const int tile_w = atlas.cols / 6, tile_h = atlas.rows / 4;
  const int row = (chart - 1) / 6, col = (chart - 1) % 6;
  const int x =
      col * tile_w +
      static_cast<int>(std::lround(std::clamp(u, 0.0f, 1.0f) * static_cast<float>(tile_w - 1)));
  const int y = row * tile_h + static_cast<int>(std::lround((1 - std::clamp(v, 0.0f, 1.0f)) *
                                                            static_cast<float>(tile_h - 1)));
  const cv::Vec3b& c = atlas.at<cv::Vec3b>(y, x);
  return Eigen::Vector3f(c[2], c[1], c[0]) / 255.0f;  // RGB
}

cv::Mat ShadeFromLabels(const LabelImages& images, const BodyModel& model,
                        const std::vector<Eigen::Vector3d>& vertices, const Camera& camera,
                        const ShadingOptions& options) {
  // Vertex normals (area-weighted) in camera coordinates.
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  std::vector<Eigen::Vector3d> normals(vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : model.triangles) {
    const Eigen::Vector3d n =
        (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int v : t) normals[v] += n;
  }
  const Eigen::Vector3d light = options.light_cam.normalized();
  cv::Mat out(images.face.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const int f = images.face.at<int>(y, x);
      if (!f) continue;
      const cv::Vec3f b = images.barycentric.at<cv::Vec3f>(y, x);
      const auto& t = model.triangles[f - 1];
      const Eigen::Vector3d n =
          (r * (b[0] * normals[t[0]] + b[1] * normals[t[1]] + b[2] * normals[t[2]])).normalized();
      const float lambert = static_cast<float>(std::abs(n.dot(-light)));
      const int chart = model.triangle_charts[f - 1];
      Eigen::Vector3f albedo = options.chart_colors ? ChartColor(chart) : options.color;
      if (!options.atlas.empty()) {
        const cv::Vec2f uv = images.uv.at<cv::Vec2f>(y, x);
        albedo = SampleAtlas(options.atlas, chart, uv[0], uv[1]);
      }
      const Eigen::Vector3f c = albedo * (options.ambient + (1 - options.ambient) * lambert);
      out.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(255 * c.z()), cv::saturate_cast<uchar>(255 * c.y()),
                    cv::saturate_cast<uchar>(255 * c.x()));
    }
  }
  return out;
}

cv::Mat CompositeOverBackground(const cv::Mat& rgb, const cv::Mat& mask,
                                const cv::Mat& background) {
  cv::Mat out;
  cv::resize(background, out, rgb.size(), 0, 0, cv::INTER_AREA);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  rgb.copyTo(out, mask);
  return out;
}

LabelMemory EstimateLabelMemory(const std::vector<Camera>& cameras,
                                const LabelSetOptions& options) {
  LabelMemory memory;
  std::uint64_t largest_pinhole = 0;
  for (const Camera& camera : cameras) {
    const std::uint64_t pixels = static_cast<std::uint64_t>(camera.width) * camera.height;
    // face 4, chart 1, uv 8, depth 4, barycentric 12, mask 1; POF limb 1; RGB 3; the file
    // being encoded (a 3-channel PNG, or a float16 row block) 3.
    const std::uint64_t per_pixel = 30 + 1 + ((options.kinds & kLabelRgb) ? 3 : 0) + 3;
    memory.per_set = std::max(memory.per_set, pixels * per_pixel);
    if (camera.model == DistortionModel::kNone) continue;
    // Each lens's remap keeps a source index per pixel (its rays, 16 bytes a pixel, while it is
    // built); the renderer's one pinhole raster (30 bytes a pixel) is the largest lens's.
    const std::uint64_t o = static_cast<std::uint64_t>(options.render.oversample);
    constexpr std::uint64_t kLargestPinhole = std::uint64_t{8192} * 8192;
    memory.shared += pixels * 4;
    largest_pinhole =
        std::max(largest_pinhole, std::min(pixels * o * o, kLargestPinhole) * 30 + pixels * 16);
  }
  memory.shared += largest_pinhole;
  return memory;
}

void ComputeLabelSet(LabelRenderer* renderer, const Camera& camera, const BodyModel& model,
                     const BodyEvaluator& evaluator, const LabelSetOptions& options,
                     LabelSet* out) {
  std::string why;
  if (!options.Check(&why)) throw Error("label options: " + why);
  LabelSet& set = *out;
  renderer->Render(camera, model, evaluator.vertices(), options.render, &set.images);
  set.keypoints_world = evaluator.keypoints();
  set.keypoints =
      LabelKeypoints(camera, set.images, model, set.keypoints_world, options.visibility);
  if (options.kinds & (kLabelPof | kLabelPofLimbs)) {
    set.pof_limb =
        PofLimbIndex(set.images, model, evaluator.vertices(), set.keypoints_world, options.pof);
  } else {
    set.pof_limb.release();
  }
  set.pof_directions_cam = LimbDirectionsInCamera(camera, evaluator.limb_directions());
  set.heatmap_sigma_px = (options.kinds & kLabelHeatmaps) ? options.heatmap_sigma_px : 0;
  if (options.kinds & kLabelRgb)
    set.rgb = ShadeFromLabels(set.images, model, evaluator.vertices(), camera, options.shading);
  else
    set.rgb.release();
}

cv::Mat EncodeIuv(const LabelImages& images, IuvChannelOrder order) {
  cv::Mat out(images.face.size(), CV_8UC3);
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const uchar i = images.chart.at<std::uint8_t>(y, x);
      const cv::Vec2f uv = images.uv.at<cv::Vec2f>(y, x);
      const uchar u = i ? cv::saturate_cast<uchar>(uv[0] * 255) : 0,
                  v = i ? cv::saturate_cast<uchar>(uv[1] * 255) : 0;
      // OpenCV stores B, G, R.
      out.at<cv::Vec3b>(y, x) =
          order == IuvChannelOrder::kRgb ? cv::Vec3b(v, u, i) : cv::Vec3b(i, u, v);
    }
  }
  return out;
}

cv::Mat IuvColorView(const LabelImages& images) {
  cv::Mat out(images.face.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const int i = images.chart.at<std::uint8_t>(y, x);
      if (!i) continue;
      const cv::Vec2f uv = images.uv.at<cv::Vec2f>(y, x);
      // Chart colour, striped by U and V so the parameterisation shows.
      const float stripes =
          0.65f + 0.35f * static_cast<float>(
                              (static_cast<int>(uv[0] * 10) + static_cast<int>(uv[1] * 10)) % 2);
      const Eigen::Vector3f c = ChartColor(i) * stripes;
      out.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(255 * c.z()), cv::saturate_cast<uchar>(255 * c.y()),
                    cv::saturate_cast<uchar>(255 * c.x()));
    }
  }
  return out;
}

cv::Mat PofColorView(const cv::Mat& pof_limb,
                     const std::array<Eigen::Vector3f, kNumLimbs>& directions_cam) {
  cv::Mat out(pof_limb.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const int l = pof_limb.at<std::int8_t>(y, x);
      if (l < 0) continue;
      const Eigen::Vector3f& d = directions_cam[l];
      // Direction (x, y, z) ∈ [−1, 1]³ → (R, G, B).
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(127.5f * (d[2] + 1)),
                                          cv::saturate_cast<uchar>(127.5f * (d[1] + 1)),
                                          cv::saturate_cast<uchar>(127.5f * (d[0] + 1)));
    }
  }
  return out;
}

cv::Mat HeatmapOverlay(const KeypointLabels& keypoints, double sigma_px, const cv::Mat& image) {
  cv::Mat out = image.clone();
  if (!(sigma_px > 0)) return out;
  cv::Mat peak(image.size(), CV_32F);
  std::vector<float> row(static_cast<size_t>(image.cols) * kNumKeypoints);
  for (int y = 0; y < out.rows; ++y) {
    std::fill(row.begin(), row.end(), 0.0f);
    HeatmapRow(keypoints, image.cols, y, sigma_px, row.data());
    for (int x = 0; x < out.cols; ++x) {
      peak.at<float>(y, x) =
          *std::max_element(row.begin() + kNumKeypoints * x, row.begin() + kNumKeypoints * (x + 1));
    }
  }
  cv::Mat peak8, colour;
  peak.convertTo(peak8, CV_8U, 255);
  cv::applyColorMap(peak8, colour, cv::COLORMAP_JET);
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const float a = 0.8f * peak.at<float>(y, x);
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      const cv::Vec3b& c = colour.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) o[k] = cv::saturate_cast<uchar>((1 - a) * o[k] + a * c[k]);
    }
  }
  return out;
}

nlohmann::json LabelRecord(const LabelSet& set, const Camera& camera, const BodyParameters& p,
                           const std::string& frame) {
  nlohmann::json j;
  j["frame"] = frame;
  j["camera"] = camera.name;
  j["image_size"] = {camera.width, camera.height};
  j["shape"] = {{"alpha", std::vector<double>(p.alpha.data(), p.alpha.data() + kNumBoneScales)},
                {"beta", std::vector<double>(p.beta.data(), p.beta.data() + kNumShapeOffsets)}};
  j["pose"] = std::vector<double>(p.pose.data(), p.pose.data() + kNumPoseDofs);
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  nlohmann::json kps = nlohmann::json::array();
  for (int k = 0; k < kNumKeypoints; ++k) {
    const Eigen::Vector3d& w = set.keypoints_world[k];
    const Eigen::Vector3d c = r * w + camera.cam_from_world.translation;
    const Eigen::Vector2d& px = set.keypoints.pixel[k];
    kps.push_back({{"name", KeypointNames()[k]},
                   {"pixel", px.allFinite() ? nlohmann::json({px.x(), px.y()}) : nlohmann::json()},
                   {"world", {w.x(), w.y(), w.z()}},
                   {"camera", {c.x(), c.y(), c.z()}},
                   {"in_image", set.keypoints.in_image[k]},
                   {"visible", set.keypoints.visible[k]}});
  }
  j["keypoints"] = kps;
  // What the POF carries on limb l's pixels (LimbKeypoints() order, docs/body_model.md).
  nlohmann::json limbs = nlohmann::json::array();
  for (const Eigen::Vector3f& d : set.pof_directions_cam) limbs.push_back({d.x(), d.y(), d.z()});
  j["limb_directions_camera"] = limbs;
  const cv::Rect box = cv::boundingRect(set.images.mask);
  j["bbox_xywh"] =
      box.area() > 0 ? nlohmann::json({box.x, box.y, box.width, box.height}) : nlohmann::json();
  j["foreground_pixels"] = cv::countNonZero(set.images.mask);
  return j;
}

std::vector<UnitFile> WriteLabelSet(const std::filesystem::path& dir, const std::string& stem,
                                    const LabelSet& set, const Camera& camera,
                                    const BodyParameters& parameters, const std::string& frame,
                                    const LabelSetOptions& options) {
  using Path = std::filesystem::path;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) ThrowInputError(dir.string(), "", "cannot create the label folder: " + ec.message());
  nlohmann::json record = LabelRecord(set, camera, parameters, frame);
  nlohmann::json files = nlohmann::json::object();
  std::vector<UnitFile> written;
  // Names the file in the record, writes it with `writer`, keeps what was written.
  auto write = [&](const char* kind, const char* suffix, const auto& writer) {
    const std::string name = stem + suffix;
    files[kind] = name;
    written.push_back({name, writer(dir / name)});
  };
  if (options.kinds & kLabelIuv) {
    write("iuv", "_iuv.png",
          [&](const Path& p) { return WritePng(p, EncodeIuv(set.images, options.iuv_order)); });
  }
  if (options.kinds & kLabelMask)
    write("mask", "_mask.png", [&](const Path& p) { return WritePng(p, set.images.mask); });
  const int w = camera.width, h = camera.height;
  if (options.kinds & kLabelPof) {
    D3P_REQUIRE(!set.pof_limb.empty()) << "the label set was computed without POF";
    write("pof", "_pof.npy", [&](const Path& p) {
      return WriteNpyByRows(p, CV_16F, h, w, 3 * kNumLimbs, [&](int y, void* row) {
        PofFieldRow(set.pof_limb, y, set.pof_directions_cam, static_cast<cv::float16_t*>(row));
      });
    });
  }
  if (options.kinds & kLabelPofLimbs) {
    D3P_REQUIRE(!set.pof_limb.empty()) << "the label set was computed without POF";
    cv::Mat limbs;
    set.pof_limb.convertTo(limbs, CV_8U, 1, 1);
    write("poflimbs", "_poflimbs.png", [&](const Path& p) { return WritePng(p, limbs); });
  }
  if (options.kinds & kLabelHeatmaps) {
    D3P_REQUIRE(set.heatmap_sigma_px > 0) << "the label set was computed without heatmaps";
    write("heatmaps", "_heatmaps.npy", [&](const Path& p) {
      return WriteNpyByRows(p, CV_16F, h, w, kNumKeypoints, [&](int y, void* row) {
        HeatmapRow(set.keypoints, w, y, set.heatmap_sigma_px, static_cast<cv::float16_t*>(row));
      });
    });
  }
  if (options.kinds & kLabelDepth)
    write("depth", "_depth.npy", [&](const Path& p) { return WriteNpy(p, set.images.depth); });
  if (options.kinds & kLabelRgb)
    write("rgb", "_rgb.png", [&](const Path& p) { return WritePng(p, set.rgb); });
  if (options.kinds & kLabelFaceId) {
    write("faceid", "_faceid.npy", [&](const Path& p) { return WriteNpy(p, set.images.face); });
    write("barycentric", "_bary.npy",
          [&](const Path& p) { return WriteNpy(p, ToHalf(set.images.barycentric)); });
  }
  record["files"] = files;
  record["iuv_channel_order"] = options.iuv_order == IuvChannelOrder::kRgb
                                    ? "rgb: R=I, G=U*255, B=V*255"
                                    : "detectron: B=I, G=U, R=V";
  const std::string record_name = LabelRecordPath(dir, stem).filename().string();
  written.push_back({record_name, WriteFileAtomic(dir / record_name, record.dump(1) + "\n")});
  return written;
}

cv::Mat LabelPreview(const LabelSet& set) {
  const cv::Mat shaded = set.rgb.empty() ? IuvColorView(set.images) : set.rgb;
  cv::Mat mask;
  cv::cvtColor(255 - set.images.mask, mask, cv::COLOR_GRAY2BGR);
  cv::Mat sheet;
  const cv::Mat pof = set.pof_limb.empty()
                          ? cv::Mat(shaded.size(), CV_8UC3, cv::Scalar(255, 255, 255))
                          : PofColorView(set.pof_limb, set.pof_directions_cam);
  cv::hconcat(std::vector<cv::Mat>{shaded, IuvColorView(set.images), mask, pof,
                                   HeatmapOverlay(set.keypoints, set.heatmap_sigma_px, shaded)},
              sheet);
  return sheet;
}

}  // namespace d3p
