#include "tests/segmentation/green_composite.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace d3p::test {
namespace {

constexpr int kScale = 4;
const cv::Scalar kGreen(55, 175, 70);  // BGR of the lit screen

}  // namespace

Figure DrawFigure(int dx) {
  cv::Mat big(kHeight * kScale, kWidth * kScale, CV_8U, cv::Scalar(0));
  auto P = [dx](double x, double y) { return cv::Point(int((x + dx) * kScale), int(y * kScale)); };
  const int s = kScale;
  cv::circle(big, P(480, 110), 38 * s, 255, cv::FILLED, cv::LINE_AA);            // head
  cv::ellipse(big, P(480, 270), {70 * s, 120 * s}, 0, 0, 360, 255, cv::FILLED);  // torso
  cv::line(big, P(480, 140), P(480, 160), 255, 30 * s);                          // neck
  // Left arm bent to the hip: a hole between arm and torso.
  cv::line(big, P(420, 190), P(350, 280), 255, 26 * s);
  cv::line(big, P(350, 280), P(415, 350), 255, 24 * s);
  // Right arm stretched out, with a hand and three fingers 3 px wide.
  cv::line(big, P(540, 190), P(700, 230), 255, 26 * s);
  cv::circle(big, P(712, 233), 16 * s, 255, cv::FILLED);
  for (int f = 0; f < 3; ++f) cv::line(big, P(722, 224 + 9 * f), P(752, 222 + 11 * f), 255, 3 * s);
  cv::line(big, P(450, 370), P(430, 560), 255, 34 * s);  // legs
  cv::line(big, P(510, 370), P(540, 560), 255, 34 * s);
  cv::ellipse(big, P(425, 568), {30 * s, 10 * s}, 0, 0, 360, 255, cv::FILLED);  // feet
  cv::ellipse(big, P(550, 568), {30 * s, 10 * s}, 0, 0, 360, 255, cv::FILLED);
  Figure figure;
  cv::Mat small;
  cv::resize(big, small, {kWidth, kHeight}, 0, 0, cv::INTER_AREA);
  small.convertTo(figure.alpha, CV_32F, 1.0 / 255);
  figure.fingers = cv::Rect(724 + dx, 218, 26, 40);
  figure.hole = cv::Rect(372 + dx, 260, 30, 40);
  return figure;
}

// The empty studio: the lit screen falling off towards the floor, the floor
// darker, a soft contact shadow under the feet; sensor noise per plate.
cv::Mat Plate(uint64_t seed, bool shadow) {
  cv::Mat plate(kHeight, kWidth, CV_32FC3);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      double light = 1.05 - 0.35 * y / kHeight - 0.1 * std::abs(x - kWidth / 2.0) / kWidth;
      if (y > 0.9 * kHeight) light *= 0.8;  // the floor
      if (shadow) {
        const double u = (x - 488.0) / 110, v = (y - 572.0) / 18;
        light *= 1 - 0.45 * std::exp(-(u * u + v * v));
      }
      for (int c = 0; c < 3; ++c) plate.at<cv::Vec3f>(y, x)[c] = float(kGreen[c] * light);
    }
  }
  cv::Mat noise(kHeight, kWidth, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  return plate + noise;
}

// The photograph as the figure's texture with a green cast, over the plate:
// I = blur(αF) + (1 − blur(α))·B, then sensor noise.
Composite Compose(const cv::Mat& photo, const Figure& figure, int motion_blur_px, uint64_t seed) {
  cv::Mat texture;
  cv::resize(photo, texture, {kWidth, kHeight});
  texture.convertTo(texture, CV_32FC3);
  texture = 0.88 * texture + 0.12 * cv::Mat(texture.size(), CV_32FC3, kGreen);
  cv::Mat alpha = figure.alpha.clone(), alpha3;
  cv::Mat premultiplied;
  cv::merge(std::vector<cv::Mat>{alpha, alpha, alpha}, alpha3);
  premultiplied = texture.mul(alpha3);
  if (motion_blur_px > 1) {
    const cv::Mat kernel = cv::Mat::ones(1, motion_blur_px, CV_32F) / motion_blur_px;
    cv::filter2D(premultiplied, premultiplied, -1, kernel);
    cv::filter2D(alpha, alpha, -1, kernel);
    cv::merge(std::vector<cv::Mat>{alpha, alpha, alpha}, alpha3);
  }
  const cv::Mat background = Plate(seed);
  cv::Mat image = premultiplied + background.mul(cv::Scalar::all(1) - alpha3);
  Composite out;
  image.convertTo(out.image, CV_8UC3);
  out.alpha = alpha;
  return out;
}

}  // namespace d3p::test
