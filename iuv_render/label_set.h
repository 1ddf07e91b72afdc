#pragma once

// One camera's complete label set for one frame (docs/labels.md): the
// rendered labels, POF, heatmaps, keypoints with visibility, and a shaded
// synthetic image; the image encodings (IUV PNG, POF/heatmap colour views),
// the writer and the preview contact sheet.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "body/body_evaluator.h"
#include "core/output_folder.h"
#include "iuv_render/label_fields.h"
#include "iuv_render/label_renderer.h"

namespace d3p {

enum LabelKind : unsigned {
  kLabelIuv = 1u << 0,       // <stem>_iuv.png
  kLabelMask = 1u << 1,      // <stem>_mask.png
  kLabelPof = 1u << 2,       // <stem>_pof.npy, float16 H×W×51
  kLabelHeatmaps = 1u << 3,  // <stem>_heatmaps.npy, float16 H×W×18
  kLabelDepth = 1u << 4,     // <stem>_depth.npy, float32 H×W (metres, 0 = background)
  kLabelRgb = 1u << 5,       // <stem>_rgb.png, shaded synthetic image
  kLabelFaceId =
      1u << 6,  // <stem>_faceid.npy, int32 H×W (triangle + 1) and <stem>_bary.npy, float16 H×W×3
  // <stem>_poflimbs.png, 8-bit H×W: limb + 1 (0 = none); with the directions in
  // labels.json it holds the whole POF: 3.3 kB against 26.7 MB of .npy for a 512² demo frame.
  kLabelPofLimbs = 1u << 7,
  kAllLabels = (1u << 8) - 1,
};
// "iuv,mask,pof,poflimbs,heatmaps,depth,rgb,faceid" ↔ bits; throws d3p::Error naming an unknown
// kind.
unsigned ParseLabelKinds(const std::string& list);
// The kinds in `kinds` as ParseLabelKinds reads them, in one order ("iuv,mask,...").
std::string LabelKindsList(unsigned kinds);

// IUV PNG channel order. kRgb: red = I, green = U·255, blue = V·255 (d3p's
// default). kDetectron: the legacy Detectron `_IUV.png` layout written by
// cv2.imwrite of an (I, U, V) array, i.e. blue = I, green = U, red = V.
enum class IuvChannelOrder { kRgb, kDetectron };

// A texture in the DensePose atlas layout: 1200 × 800 (or any 6 × 4 tiles),
// chart I in tile row (I − 1) / 6, column (I − 1) % 6; inside a tile, column
// U·(tile − 1) and row (1 − V)·(tile − 1), as DensePose's texture transfer reads it.
Eigen::Vector3f SampleAtlas(const cv::Mat& atlas_bgr, int chart, float u, float v);

struct ShadingOptions {
  bool chart_colors = false;  // per-chart colours instead of one skin colour
  cv::Mat atlas;              // BGR texture in the DensePose atlas layout; wins over both colours
  Eigen::Vector3f color{0.80f, 0.68f, 0.60f};  // RGB
  Eigen::Vector3d light_cam{
      0, 0, -1};  // direction the light comes from (camera frame; toward the camera)
  float ambient = 0.3f;
};

struct LabelSetOptions {
  unsigned kinds = kAllLabels;
  LabelRenderOptions render;
  PofOptions pof;
  VisibilityOptions visibility;
  double heatmap_sigma_px = 3.0;
  IuvChannelOrder iuv_order = IuvChannelOrder::kRgb;
  ShadingOptions shading;

  bool Check(std::string* why) const;
};

// The dense POF (H×W×51) and heatmap (H×W×18) arrays are kept compact, as
// the limb map with the 17 directions and as the keypoints with σ: they are
// expanded row by row when written (PofFieldRow, HeatmapRow), or whole by
// PofField and KeypointHeatmaps for consumers that want them in memory.
struct LabelSet {
  LabelImages images;
  cv::Mat pof_limb;  // CV_8S limb index per pixel, −1 none; empty unless POF was asked for
  std::array<Eigen::Vector3f, kNumLimbs> pof_directions_cam;  // unit limb directions, camera frame
  double heatmap_sigma_px = 0;                                // 0 unless heatmaps were asked for
  cv::Mat rgb;  // CV_8UC3 BGR, empty unless rgb was asked for
  KeypointLabels keypoints;
  std::array<Eigen::Vector3d, kNumKeypoints> keypoints_world;
};

// About how much memory labels of `cameras` take: `per_set` for each label
// set in memory (its images and the file being encoded), `shared` once (the
// renderer's pinhole raster for distorted lenses and each lens's remap).
struct LabelMemory {
  std::uint64_t per_set = 0, shared = 0;
};
LabelMemory EstimateLabelMemory(const std::vector<Camera>& cameras, const LabelSetOptions& options);

// Labels for `evaluator`'s last full Evaluate() of `model`, seen by `camera`,
// into `set` (its big buffers are reused frame to frame).
void ComputeLabelSet(LabelRenderer* renderer, const Camera& camera, const BodyModel& model,
                     const BodyEvaluator& evaluator, const LabelSetOptions& options, LabelSet* set);

// Flat-or-smooth Lambert shading computed from the labels (exact under any lens).
cv::Mat ShadeFromLabels(const LabelImages& images, const BodyModel& model,
                        const std::vector<Eigen::Vector3d>& vertices, const Camera& camera,
                        const ShadingOptions& options);
// The shaded body over `background` (resized to fit) by the mask: background replacement.
cv::Mat CompositeOverBackground(const cv::Mat& rgb, const cv::Mat& mask, const cv::Mat& background);

cv::Mat EncodeIuv(const LabelImages& images, IuvChannelOrder order);  // CV_8UC3, as written to PNG
// Colour views for people: chart colours shaded by U; POF direction as RGB.
cv::Mat IuvColorView(const LabelImages& images);
cv::Mat PofColorView(const cv::Mat& pof_limb,
                     const std::array<Eigen::Vector3f, kNumLimbs>& directions_cam);
// The strongest of the 18 heatmaps over `image` (nothing when sigma_px is 0).
cv::Mat HeatmapOverlay(const KeypointLabels& keypoints, double sigma_px, const cv::Mat& image);

// The per-frame record (camera, shape, pose, keypoints 2D/3D, visibility, box).
nlohmann::json LabelRecord(const LabelSet& set, const Camera& camera,
                           const BodyParameters& parameters, const std::string& frame);

// Writes the asked-for files as <dir>/<stem>_<kind>.<ext>, each atomically,
// and <stem>_labels.json last. Returns the files written (names relative to
// `dir`) with their sizes and digests, for the output folder's journal.
std::vector<UnitFile> WriteLabelSet(const std::filesystem::path& dir, const std::string& stem,
                                    const LabelSet& set, const Camera& camera,
                                    const BodyParameters& parameters, const std::string& frame,
                                    const LabelSetOptions& options);

// shaded | IUV | mask | POF | heatmaps over the shaded image, side by side.
cv::Mat LabelPreview(const LabelSet& set);

}  // namespace d3p
