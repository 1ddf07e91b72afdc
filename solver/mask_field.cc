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
  const cv::Mat outside = 1 - inside_;
  if (area_ > 0) {
    cv::distanceTransform(outside, distance_, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  } else {
    distance_ = cv::Mat(height_, width_, CV_32F, cv::Scalar(0));  // nothing to pull towards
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

double MaskField::Outside(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  if (gradient) gradient->setZero();
  if (!p.allFinite()) return 0;
  // Beyond the image: the border's value plus the distance to the border.
  const Eigen::Vector2d clamped(std::clamp(p.x(), 0.0, width_ - 1.0),
                                std::clamp(p.y(), 0.0, height_ - 1.0));
  const Eigen::Vector2d beyond = p - clamped;
  const int x0 = std::min(int(clamped.x()), width_ - 2 < 0 ? 0 : width_ - 2);
  const int y0 = std::min(int(clamped.y()), height_ - 2 < 0 ? 0 : height_ - 2);
  const int x1 = std::min(x0 + 1, width_ - 1), y1 = std::min(y0 + 1, height_ - 1);
  const double fx = clamped.x() - x0, fy = clamped.y() - y0;
  const float* r0 = distance_.ptr<float>(y0);
  const float* r1 = distance_.ptr<float>(y1);
  const double d00 = r0[x0], d10 = r0[x1], d01 = r1[x0], d11 = r1[x1];
  const double top = d00 + fx * (d10 - d00), bottom = d01 + fx * (d11 - d01);
  double d = top + fy * (bottom - top) + beyond.norm() - 0.5;
  if (d <= 0) return 0;
  if (gradient) {
    *gradient = Eigen::Vector2d((1 - fy) * (d10 - d00) + fy * (d11 - d01), bottom - top);
    if (beyond.x() != 0) gradient->x() = 0;
    if (beyond.y() != 0) gradient->y() = 0;
    if (beyond.norm() > 0) *gradient += beyond / beyond.norm();
  }
  return d;
}

}  // namespace d3p
