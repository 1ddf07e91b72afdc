#pragma once

// What the solver needs of an observed silhouette, precomputed once per mask:
// the Euclidean distance from every pixel to the nearest mask pixel (OpenCV's
// exact distance transform), read bilinearly, and evenly spaced samples of
// the mask's outline (outer contours and holes) for the reverse direction.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace d3p {

struct MaskFieldOptions {
  double contour_spacing_px = 6;  // distance between outline samples along the contour

  bool Check(std::string* why) const;
};

class MaskField {
 public:
  MaskField() = default;
  // `mask`: CV_8U, non-zero on the subject. Throws d3p::Error on an empty image.
  explicit MaskField(const cv::Mat& mask, const MaskFieldOptions& options = {});

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0; }
  // Whether the pixel nearest `p` is on the subject (false outside the image).
  bool Inside(const Eigen::Vector2d& p) const;
  // How far `p` lies outside the silhouette (pixels): the distance transform
  // read bilinearly, less half a pixel so that the silhouette's edge (half way
  // between a mask pixel's centre and its outside neighbour's) reads 0;
  // 0 inside. Points beyond the image read from its border plus the distance
  // to it. `gradient` (optional) gets d/dp.
  double Outside(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;
  // Outline samples (pixels on the subject next to the background).
  const std::vector<Eigen::Vector2d>& contour() const { return contour_; }
  int area() const { return area_; }

 private:
  int width_ = 0, height_ = 0, area_ = 0;
  cv::Mat inside_;    // CV_8U 0/1
  cv::Mat distance_;  // CV_32F: to the nearest mask pixel
  std::vector<Eigen::Vector2d> contour_;
};

}  // namespace d3p
