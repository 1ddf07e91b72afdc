#include "solver/mask_field.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace d3p {

bool MaskFieldOptions::Check(std::string* why) const {
  if (!(contour_spacing_px >= 1 && contour_spacing_px <= 1000)) {
    *why = "contour_spacing_px must lie in [1, 1000], got " + FormatDouble(contour_spacing_px);
    return false;
  }
  return true;
}

MaskField::MaskField(const cv::Mat& mask, const MaskFieldOptions& options) {
  D3P_REQUIRE(!mask.empty() && mask.type() == CV_8UC1) << "mask: expected a non-empty 8-bit image";
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "mask options: " << why;
  width_ = mask.cols;
  height_ = mask.rows;
  cv::compare(mask, 0, inside_, cv::CMP_GT);
  area_ = cv::countNonZero(inside_);
  inside_ /= 255;
  // distanceTransform measures to the nearest zero pixel: zero on the subject.
  cv::Mat outside = 1 - inside_, distance;
  cv::distanceTransform(outside, distance, labels_, cv::DIST_L2, cv::DIST_MASK_5,
                        cv::DIST_LABEL_PIXEL);
  int max_label = 0;
  for (int y = 0; y < height_; ++y) {
    const int* l = labels_.ptr<int>(y);
    for (int x = 0; x < width_; ++x) max_label = std::max(max_label, l[x]);
  }
  label_pixel_.assign(size_t(max_label) + 1, cv::Point(-1, -1));
  for (int y = 0; y < height_; ++y) {
    const unsigned char* in = inside_.ptr<unsigned char>(y);
    const int* l = labels_.ptr<int>(y);
    for (int x = 0; x < width_; ++x) {
      if (in[x]) label_pixel_[size_t(l[x])] = cv::Point(x, y);
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(inside_, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  for (const std::vector<cv::Point>& c : contours) {
    double walked = options.contour_spacing_px;  // take the first point
    for (size_t i = 0; i < c.size(); ++i) {
      if (i > 0) walked += std::hypot(c[i].x - c[i - 1].x, c[i].y - c[i - 1].y);
      if (walked >= options.contour_spacing_px) {
        contour_.emplace_back(c[i].x, c[i].y);
        walked = 0;
      }
    }
  }
}

bool MaskField::Inside(const Eigen::Vector2d& p) const {
  const long x = std::lround(p.x()), y = std::lround(p.y());
  if (!(x >= 0 && y >= 0 && x < width_ && y < height_)) return false;
  return inside_.at<unsigned char>(int(y), int(x)) != 0;
}

Eigen::Vector2d MaskField::NearestInside(const Eigen::Vector2d& p) const {
  const double cx = std::clamp(std::isfinite(p.x()) ? p.x() : 0.0, 0.0, width_ - 1.0);
  const double cy = std::clamp(std::isfinite(p.y()) ? p.y() : 0.0, 0.0, height_ - 1.0);
  const int x = int(std::lround(cx)), y = int(std::lround(cy));
  if (inside_.at<unsigned char>(y, x)) return {double(x), double(y)};
  const cv::Point q = label_pixel_[size_t(labels_.at<int>(y, x))];
  if (q.x < 0) return {cx, cy};  // an empty mask: nothing to pull towards
  return {double(q.x), double(q.y)};
}

}  // namespace d3p
