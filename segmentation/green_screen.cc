#include "segmentation/green_screen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.h"

namespace d3p {
namespace {

constexpr double kMinLuma = 16;  // chroma is not scaled up further below this luma

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

void RequireBgr(const cv::Mat& image, const char* what) {
  D3P_REQUIRE(!image.empty() && image.type() == CV_8UC3)
      << what << ": an 8-bit BGR image is needed, got "
      << (image.empty() ? std::string("an empty image")
                        : "type " + std::to_string(image.type()) + " with " +
                              std::to_string(image.channels()) + " channels");
}

double Median(std::vector<double>& v) {
  D3P_CHECK(!v.empty()) << "median of nothing";
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Luma and raw chroma (Cb − 128, Cr − 128) of every sampled pixel.
struct Samples {
  std::vector<double> luma, cb, cr;
  void Add(const cv::Vec3b& ycrcb) {
    luma.push_back(ycrcb[0]);
    cr.push_back(ycrcb[1] - 128.0);
    cb.push_back(ycrcb[2] - 128.0);
  }
};

// The key from samples: median luma, then the median of the chroma scaled to
// it, then the spread from the samples nearest that median (the screen's).
KeyColour KeyFromSamples(Samples& s) {
  D3P_REQUIRE(!s.luma.empty()) << "no pixels to learn the key colour from";
  KeyColour key;
  key.samples = static_cast<int>(s.luma.size());
  std::vector<double> luma = s.luma;
  key.luma = Median(luma);
  std::vector<double> cb(s.cb.size()), cr(s.cr.size());
  for (size_t i = 0; i < s.luma.size(); ++i) {
    const double scale = key.luma / std::max(s.luma[i], kMinLuma);
    cb[i] = s.cb[i] * scale;
    cr[i] = s.cr[i] * scale;
  }
  std::vector<double> cb_sorted = cb, cr_sorted = cr;
  key.chroma = {Median(cb_sorted), Median(cr_sorted)};
  std::vector<double> distance(cb.size());
  for (size_t i = 0; i < cb.size(); ++i)
    distance[i] = (Eigen::Vector2d(cb[i], cr[i]) - key.chroma).norm();
  // The median distance of a 2D Gaussian is 1.1774 σ.
  key.spread = std::max(0.5, Median(distance) / 1.1774);
  return key;
}

}  // namespace

std::string KeyColour::Describe() const {
  char text[160];
  std::snprintf(text, sizeof(text),
                "key chroma (Cb %.1f, Cr %.1f) at luma %.0f, spread %.2f, from %d pixels",
                chroma.x() + 128, chroma.y() + 128, luma, spread, samples);
  return text;
}

bool GreenScreenOptions::Check(std::string* why) const {
  if (!(border_share > 0 && border_share < 0.5))
    return Fail(why, "border_share must be in (0, 0.5), got " + FormatDouble(border_share));
  if (!(key_sigmas > 0))
    return Fail(why, "key_sigmas must be positive, got " + FormatDouble(key_sigmas));
  if (!(min_key_distance >= 0))
    return Fail(why,
                "min_key_distance must be non-negative, got " + FormatDouble(min_key_distance));
  if (!(foreground_distance > 0))
    return Fail(why,
                "foreground_distance must be positive, got " + FormatDouble(foreground_distance));
  if (foreground_radius_px < 1)
    return Fail(why, "foreground_radius_px must be at least 1, got " +
                         std::to_string(foreground_radius_px));
  if (open_radius_px < 0)
    return Fail(why, "open_radius_px must be non-negative, got " + std::to_string(open_radius_px));
  if (!(min_component_share >= 0 && min_component_share <= 1))
    return Fail(why,
                "min_component_share must be in [0, 1], got " + FormatDouble(min_component_share));
  if (!(max_hole_share >= 0 && max_hole_share < 1))
    return Fail(why, "max_hole_share must be in [0, 1), got " + FormatDouble(max_hole_share));
  return true;
}

KeyColour LearnKeyFromBorder(const cv::Mat& bgr, const GreenScreenOptions& options) {
  RequireBgr(bgr, "key colour");
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "green-screen options: " << why;
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  const int band =
      std::max(1, static_cast<int>(options.border_share * std::min(bgr.rows, bgr.cols)));
  Samples s;
  for (int y = 0; y < ycrcb.rows; ++y) {
    const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
    const bool edge_row = y < band || y >= ycrcb.rows - band;
    for (int x = 0; x < ycrcb.cols; ++x) {
      if (!edge_row && x == band) x = ycrcb.cols - band;  // skip the inside
      s.Add(row[x]);
    }
  }
  return KeyFromSamples(s);
}

KeyColour LearnKeyFromPlates(std::span<const cv::Mat> plates) {
  D3P_REQUIRE(!plates.empty()) << "key colour: no background plate given";
  Samples s;
  for (const cv::Mat& plate : plates) {
    RequireBgr(plate, "background plate");
    cv::Mat ycrcb;
    cv::cvtColor(plate, ycrcb, cv::COLOR_BGR2YCrCb);
    // Every other pixel of every other row: plenty for medians.
    for (int y = 0; y < ycrcb.rows; y += 2) {
      const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
      for (int x = 0; x < ycrcb.cols; x += 2) s.Add(row[x]);
    }
  }
  return KeyFromSamples(s);
}

Matte PullMatte(const cv::Mat& bgr, const KeyColour& key, const GreenScreenOptions& options) {
  RequireBgr(bgr, "green-screen segmentation");
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "green-screen options: " << why;
  D3P_REQUIRE(key.samples > 0) << "green-screen segmentation: the key colour was never learnt";
  cv::Mat ycrcb;
  cv::cvtColor(bgr, ycrcb, cv::COLOR_BGR2YCrCb);
  const int rows = bgr.rows, cols = bgr.cols;
  // Chroma distance to the key, luma-normalised.
  cv::Mat distance(rows, cols, CV_32F), foreground(rows, cols, CV_32F);
  const double t0 = std::max(options.key_sigmas * key.spread, options.min_key_distance);
  const double t_fg = std::max(options.foreground_distance, t0 + 1);
  for (int y = 0; y < rows; ++y) {
    const cv::Vec3b* p = ycrcb.ptr<cv::Vec3b>(y);
    float* d = distance.ptr<float>(y);
    float* f = foreground.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const double scale = key.luma / std::max<double>(p[x][0], kMinLuma);
      const double cb = (p[x][2] - 128.0) * scale - key.chroma.x(),
                   cr = (p[x][1] - 128.0) * scale - key.chroma.y();
      d[x] = static_cast<float>(std::sqrt(cb * cb + cr * cr));
      f[x] = d[x] >= t_fg ? 1.f : 0.f;
    }
  }
  // The foreground's own distance around each pixel: the alpha's 1.
  const cv::Size window(2 * options.foreground_radius_px + 1, 2 * options.foreground_radius_px + 1);
  cv::Mat near_sum, near_count;
  cv::boxFilter(distance.mul(foreground), near_sum, CV_32F, window, {-1, -1}, false);
  cv::boxFilter(foreground, near_count, CV_32F, window, {-1, -1}, false);
  Matte out;
  out.alpha.create(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    const float* d = distance.ptr<float>(y);
    const float* sum = near_sum.ptr<float>(y);
    const float* count = near_count.ptr<float>(y);
    unsigned char* a = out.alpha.ptr<unsigned char>(y);
    for (int x = 0; x < cols; ++x) {
      // Definite foreground is 1; between, the ramp ends at the nearby foreground's distance.
      const double one = count[x] > 0.5f ? std::max<double>(sum[x] / count[x], t_fg) : t_fg;
      const double alpha = d[x] >= t_fg ? 1.0 : std::clamp((d[x] - t0) / (one - t0), 0.0, 1.0);
      a[x] = static_cast<unsigned char>(std::lround(255 * alpha));
    }
  }
  // Cleanup on the mask.
  cv::Mat mask = out.alpha >= 128;
  if (options.open_radius_px > 0) {
    const int k = 2 * options.open_radius_px + 1;
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int i = 1; i < n; ++i) largest = std::max(largest, stats.at<int>(i, cv::CC_STAT_AREA));
  std::vector<unsigned char> keep(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    keep[size_t(i)] = stats.at<int>(i, cv::CC_STAT_AREA) >= options.min_component_share * largest;
    (keep[size_t(i)] ? out.components : out.dropped_components) += 1;
  }
  for (int y = 0; y < rows; ++y) {
    const int* l = labels.ptr<int>(y);
    unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < cols; ++x) m[x] = keep[size_t(l[x])] ? 255 : 0;
  }
  // Holes: background components that do not touch the border and are small.
  cv::Mat background = mask == 0, hole_labels, hole_stats;
  const int holes =
      cv::connectedComponentsWithStats(background, hole_labels, hole_stats, centroids, 4, CV_32S);
  const double max_hole = options.max_hole_share * rows * cols;
  std::vector<unsigned char> fill(static_cast<size_t>(holes), 0);
  for (int i = 1; i < holes; ++i) {
    const int x = hole_stats.at<int>(i, cv::CC_STAT_LEFT),
              y = hole_stats.at<int>(i, cv::CC_STAT_TOP),
              w = hole_stats.at<int>(i, cv::CC_STAT_WIDTH),
              h = hole_stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool touches = x == 0 || y == 0 || x + w == cols || y + h == rows;
    fill[size_t(i)] = !touches && hole_stats.at<int>(i, cv::CC_STAT_AREA) <= max_hole;
    out.holes_filled += fill[size_t(i)];
  }
  // The alpha follows the mask: 0 away from the kept foreground, 255 in filled holes.
  cv::Mat near_kept;
  cv::dilate(mask, near_kept, cv::Mat(), {-1, -1}, options.foreground_radius_px);
  for (int y = 0; y < rows; ++y) {
    const int* h = hole_labels.ptr<int>(y);
    unsigned char* m = mask.ptr<unsigned char>(y);
    unsigned char* a = out.alpha.ptr<unsigned char>(y);
    const unsigned char* k = near_kept.ptr<unsigned char>(y);
    for (int x = 0; x < cols; ++x) {
      if (fill[size_t(h[x])]) {
        m[x] = 255;
        a[x] = 255;
      } else if (!k[x] || (!m[x] && a[x] >= 128)) {
        a[x] = 0;
      }
    }
  }
  out.mask = mask;
  if (options.despill) {
    out.despilled = bgr.clone();
    for (int y = 0; y < rows; ++y) {
      cv::Vec3b* p = out.despilled.ptr<cv::Vec3b>(y);
      const unsigned char* a = out.alpha.ptr<unsigned char>(y);
      for (int x = 0; x < cols; ++x) {
        if (a[x] == 0) continue;
        p[x][1] = std::min(p[x][1], std::max(p[x][0], p[x][2]));
      }
    }
  }
  return out;
}

}  // namespace d3p
