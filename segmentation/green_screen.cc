#include "segmentation/green_screen.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.h"

namespace d3p {
namespace {

constexpr double kMinLuma = 16;         // chroma is not scaled up further below this luma
constexpr int64_t kMaxSamples = 50000;  // enough for the key's medians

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

// The 8-connected components of a binary image: labels, and per label
// (0: the zeros) its area and box. OpenCV's labelling without statistics,
// then one pass for them, is several times faster than with them.
struct Component {
  int area = 0;
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // inclusive box
};
std::vector<Component> LabelComponents(const cv::Mat& binary, cv::Mat* labels) {
  const int n = cv::connectedComponents(binary, *labels, 8, CV_32S);
  std::vector<Component> out(static_cast<size_t>(n));
  for (Component& c : out) {
    c.x0 = binary.cols;
    c.y0 = binary.rows;
  }
  // Run by run along each row: labels come in long runs.
  for (int y = 0; y < labels->rows; ++y) {
    const int* l = labels->ptr<int>(y);
    for (int x = 0; x < labels->cols;) {
      const int label = l[x];
      int end = x + 1;
      while (end < labels->cols && l[end] == label) ++end;
      Component& c = out[size_t(label)];
      c.area += end - x;
      c.x0 = std::min(c.x0, x);
      c.x1 = std::max(c.x1, end - 1);
      c.y0 = std::min(c.y0, y);
      c.y1 = std::max(c.y1, y);
      x = end;
    }
  }
  return out;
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
  const int band =
      std::max(1, static_cast<int>(options.border_share * std::min(bgr.rows, bgr.cols)));
  // The band as four strips: top, bottom, and the left and right between them.
  const int inner = std::max(0, bgr.rows - 2 * band);
  const cv::Rect strips[4] = {{0, 0, bgr.cols, band},
                              {0, bgr.rows - band, bgr.cols, band},
                              {0, band, band, inner},
                              {bgr.cols - band, band, band, inner}};
  // Every step-th pixel, so that at most kMaxSamples are taken.
  int64_t total = 0;
  for (const cv::Rect& strip : strips) total += strip.area();
  const int64_t step = std::max<int64_t>(1, (total + kMaxSamples - 1) / kMaxSamples);
  Samples s;
  cv::Mat ycrcb;
  int64_t i = 0;
  for (const cv::Rect& strip : strips) {
    if (strip.area() == 0) continue;
    cv::cvtColor(bgr(strip), ycrcb, cv::COLOR_BGR2YCrCb);
    for (int y = 0; y < ycrcb.rows; ++y) {
      const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
      for (int x = 0; x < ycrcb.cols; ++x, ++i) {
        if (i % step == 0) s.Add(row[x]);
      }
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
    // A regular grid of at most kMaxSamples pixels per plate.
    const int step = std::max(1, static_cast<int>(std::sqrt(double(plate.total()) / kMaxSamples)));
    for (int y = 0; y < ycrcb.rows; y += step) {
      const cv::Vec3b* row = ycrcb.ptr<cv::Vec3b>(y);
      for (int x = 0; x < ycrcb.cols; x += step) s.Add(row[x]);
    }
  }
  return KeyFromSamples(s);
}

Matte PullMatte(const cv::Mat& bgr, const KeyColour& key, const GreenScreenOptions& options) {
  RequireBgr(bgr, "green-screen segmentation");
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "green-screen options: " << why;
  D3P_REQUIRE(key.samples > 0) << "green-screen segmentation: the key colour was never learnt";
  const int rows = bgr.rows, cols = bgr.cols;
  float scale_of_luma[256];
  for (int y = 0; y < 256; ++y)
    scale_of_luma[y] = static_cast<float>(key.luma / std::max<double>(y, kMinLuma));
  const float t0 =
      static_cast<float>(std::max(options.key_sigmas * key.spread, options.min_key_distance));
  const float t_fg = std::max(static_cast<float>(options.foreground_distance), t0 + 1);
  const float kx = static_cast<float>(key.chroma.x()), ky = static_cast<float>(key.chroma.y());
  // Chroma distance to the key, luma-normalised, and the definite foreground
  // (at least t_fg), in row stripes on every core.
  cv::Mat distance(rows, cols, CV_32F), definite(rows, cols, CV_8U);
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    std::vector<float> cb(static_cast<size_t>(cols)), cr(static_cast<size_t>(cols));
    cv::Mat ycrcb;
    cv::cvtColor(bgr.rowRange(range.start, range.end), ycrcb, cv::COLOR_BGR2YCrCb);
    for (int y = range.start; y < range.end; ++y) {
      const cv::Vec3b* p = ycrcb.ptr<cv::Vec3b>(y - range.start);
      for (int x = 0; x < cols; ++x) {
        const float scale = scale_of_luma[p[x][0]];
        cb[size_t(x)] = (p[x][2] - 128.f) * scale - kx;
        cr[size_t(x)] = (p[x][1] - 128.f) * scale - ky;
      }
      float* d = distance.ptr<float>(y);
      cv::hal::magnitude32f(cb.data(), cr.data(), d, cols);
      unsigned char* u = definite.ptr<unsigned char>(y);
      for (int x = 0; x < cols; ++x) u[x] = d[x] >= t_fg ? 255 : 0;
    }
  });
  Matte out;
  out.alpha = cv::Mat::zeros(rows, cols, CV_8U);
  out.mask = cv::Mat::zeros(rows, cols, CV_8U);
  if (options.despill) out.despilled = bgr.clone();
  // Everything else happens near the definite foreground: its box, widened
  // by four foreground windows (edge bands are narrower; the dilation below
  // stays inside). Sensor noise on the screen stays below t_fg.
  const int r = options.foreground_radius_px, margin = 4 * r + 2;
  const cv::Rect box =
      (cv::boundingRect(definite) - cv::Point(margin, margin) + cv::Size(2 * margin, 2 * margin)) &
      cv::Rect(0, 0, cols, rows);
  if (box.area() == 0) return out;
  const cv::Mat d_box = distance(box);
  // The ramp's 1: the mean distance of the foreground around the pixel (at
  // least t_fg); alpha 0 up to t0, ramping to that, 1 on the foreground.
  // 8-bit (the distance saturated at 255) so that the window sums are
  // integer ones: at most (2r + 1)² · 255 = 43,095 for r = 6 fits 16 bits.
  cv::Mat foreground(box.size(), CV_8U), foreground_distance(box.size(), CV_8U);
  for (int y = 0; y < box.height; ++y) {
    const float* d = d_box.ptr<float>(y);
    unsigned char* f = foreground.ptr<unsigned char>(y);
    unsigned char* fd = foreground_distance.ptr<unsigned char>(y);
    for (int x = 0; x < box.width; ++x) {
      f[x] = d[x] >= t_fg ? 1 : 0;
      fd[x] = f[x] ? static_cast<unsigned char>(std::min(d[x], 255.f)) : 0;
    }
  }
  const cv::Size window(2 * r + 1, 2 * r + 1);
  const int sum_depth = window.area() * 255 <= 65535 ? CV_16U : CV_32S;
  cv::Mat near_sum, near_count;
  cv::boxFilter(foreground_distance, near_sum, sum_depth, window, {-1, -1}, false,
                cv::BORDER_CONSTANT);
  cv::boxFilter(foreground, near_count, sum_depth, window, {-1, -1}, false, cv::BORDER_CONSTANT);
  near_sum.convertTo(near_sum, CV_32F);
  near_count.convertTo(near_count, CV_32F);
  cv::Mat alpha = out.alpha(box), mask = out.mask(box);
  cv::parallel_for_(cv::Range(0, box.height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const float* d = d_box.ptr<float>(y);
      const float* sum = near_sum.ptr<float>(y);
      const float* count = near_count.ptr<float>(y);
      unsigned char* a = alpha.ptr<unsigned char>(y);
      unsigned char* m = mask.ptr<unsigned char>(y);
      for (int x = 0; x < box.width; ++x) {
        const float one = count[x] > 0.5f ? std::max(sum[x] / count[x], t_fg) : t_fg;
        const float value = d[x] >= t_fg ? 1.f : std::clamp((d[x] - t0) / (one - t0), 0.f, 1.f);
        a[x] = static_cast<unsigned char>(255.f * value + 0.5f);
        m[x] = a[x] >= 128 ? 255 : 0;
      }
    }
  });
  // Cleanup on the mask: an opening, then the components (8-connected).
  if (options.open_radius_px > 0) {
    const int k = 2 * options.open_radius_px + 1;
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}), {-1, -1}, 1,
                     cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  cv::Mat labels;
  const std::vector<Component> components = LabelComponents(mask, &labels);
  int largest = 0;
  for (size_t i = 1; i < components.size(); ++i) largest = std::max(largest, components[i].area);
  cv::Rect kept_box;
  std::vector<unsigned char> keep(components.size(), 0);
  for (size_t i = 1; i < components.size(); ++i) {
    const Component& c = components[i];
    keep[i] = c.area >= options.min_component_share * largest;
    if (keep[i]) {
      ++out.components;
      const cv::Rect b(c.x0, c.y0, c.x1 - c.x0 + 1, c.y1 - c.y0 + 1);
      kept_box = kept_box.area() ? (kept_box | b) : b;
    } else {
      ++out.dropped_components;
    }
  }
  if (out.dropped_components) {
    for (int y = 0; y < box.height; ++y) {
      const int* l = labels.ptr<int>(y);
      unsigned char* m = mask.ptr<unsigned char>(y);
      for (int x = 0; x < box.width; ++x) m[x] = keep[size_t(l[x])] ? m[x] : 0;
    }
  }
  // Holes: background components inside the kept foreground's box (with a
  // pixel of margin) that do not reach the margin and are small.
  cv::Mat filled = cv::Mat::zeros(box.size(), CV_8U);
  if (kept_box.area()) {
    const cv::Rect inner =
        (kept_box - cv::Point(1, 1) + cv::Size(2, 2)) & cv::Rect(0, 0, box.width, box.height);
    const cv::Mat background = mask(inner) == 0;
    cv::Mat hole_labels;
    const std::vector<Component> holes = LabelComponents(background, &hole_labels);
    const double max_hole = options.max_hole_share * rows * cols;
    std::vector<unsigned char> fill(holes.size(), 0);
    for (size_t i = 1; i < holes.size(); ++i) {
      const Component& h = holes[i];
      const bool touches =
          h.x0 == 0 || h.y0 == 0 || h.x1 == inner.width - 1 || h.y1 == inner.height - 1;
      fill[i] = !touches && h.area <= max_hole;
      out.holes_filled += fill[i];
    }
    if (out.holes_filled) {
      cv::Mat f = filled(inner);
      for (int y = 0; y < inner.height; ++y) {
        const int* h = hole_labels.ptr<int>(y);
        unsigned char* q = f.ptr<unsigned char>(y);
        for (int x = 0; x < inner.width; ++x) q[x] = fill[size_t(h[x])] ? 255 : 0;
      }
    }
  }
  // The alpha follows the mask: 0 away from the kept foreground and where a
  // dropped component was, 255 in filled holes; despill where alpha > 0.
  cv::Mat near_kept;
  cv::dilate(mask, near_kept, cv::getStructuringElement(cv::MORPH_RECT, window), {-1, -1}, 1,
             cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat despilled = options.despill ? out.despilled(box) : cv::Mat();
  cv::parallel_for_(cv::Range(0, box.height), [&](const cv::Range& range) {
    for (int y = range.start; y < range.end; ++y) {
      const unsigned char* hole = filled.ptr<unsigned char>(y);
      const unsigned char* near = near_kept.ptr<unsigned char>(y);
      unsigned char* m = mask.ptr<unsigned char>(y);
      unsigned char* a = alpha.ptr<unsigned char>(y);
      for (int x = 0; x < box.width; ++x) {
        if (hole[x]) {
          m[x] = 255;
          a[x] = 255;
        } else if (!near[x] || (a[x] >= 128 && !m[x])) {
          a[x] = 0;
        }
      }
      if (despilled.empty()) continue;
      cv::Vec3b* p = despilled.ptr<cv::Vec3b>(y);
      for (int x = 0; x < box.width; ++x) {
        if (a[x]) p[x][1] = std::min(p[x][1], std::max(p[x][0], p[x][2]));
      }
    }
  });
  return out;
}

}  // namespace d3p
