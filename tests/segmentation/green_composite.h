#pragma once

// Test scenes for green-screen segmentation with an exactly known alpha: a
// standing figure (drawn 4x larger and area-averaged) textured with a
// photograph, on a shaded green studio plate with a darker floor, a contact
// shadow, a green cast on the actor and sensor noise; optionally motion blur.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>

namespace d3p::test {

inline const std::filesystem::path kOpencvData = "/usr/share/doc/opencv-doc/examples/data";

inline constexpr int kWidth = 960, kHeight = 600;

// The figure's alpha (CV_32F, 0..1), and the regions checks look at: its
// fingers, and the hole between its bent arm and its torso.
struct Figure {
  cv::Mat alpha;
  cv::Rect fingers, hole;
};
// Shifted `dx` pixels to the right.
Figure DrawFigure(int dx = 0);

// The empty studio (BGR, float), with sensor noise of the seed.
cv::Mat Plate(uint64_t seed, bool shadow = true);

struct Composite {
  cv::Mat image;  // BGR
  cv::Mat alpha;  // CV_32F, the truth
};
// I = blur(αF) + (1 − blur(α))·B, F the photo with a green cast.
Composite Compose(const cv::Mat& photo, const Figure& figure, int motion_blur_px, uint64_t seed);

}  // namespace d3p::test
