// Green-screen segmentation against composites with an exactly known alpha:
// a standing figure (drawn 4x larger and area-averaged, so its edge alpha is
// exact) textured with a real photograph from Debian's opencv-doc, pasted
// on a shaded green studio plate with a darker floor, a contact shadow, a
// green cast on the actor and sensor noise; also with motion blur.

#include "segmentation/green_screen.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace d3p {
namespace {

const std::filesystem::path kOpencvData = "/usr/share/doc/opencv-doc/examples/data";

constexpr int kWidth = 960, kHeight = 600, kScale = 4;
const cv::Scalar kGreen(55, 175, 70);  // BGR of the lit screen

// The figure's alpha (CV_32F, 0..1), and the regions the checks look at:
// its fingers, and the hole between its bent arm and its torso.
struct Figure {
  cv::Mat alpha;
  cv::Rect fingers, hole;
};

Figure DrawFigure() {
  cv::Mat big(kHeight * kScale, kWidth * kScale, CV_8U, cv::Scalar(0));
  auto P = [](double x, double y) { return cv::Point(int(x * kScale), int(y * kScale)); };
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
  figure.fingers = cv::Rect(724, 218, 26, 40);
  figure.hole = cv::Rect(372, 260, 30, 40);
  return figure;
}

// The empty studio: the lit screen falling off towards the floor, the floor
// darker, a soft contact shadow under the feet; sensor noise per plate.
cv::Mat Plate(uint64_t seed, bool shadow = true) {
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

struct Composite {
  cv::Mat image;  // BGR
  cv::Mat alpha;  // CV_32F, the truth
};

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

struct Scores {
  double iou = 0, boundary_px = 0, alpha_error = 0, band_alpha_error = 0;
};

Scores Score(const Matte& matte, const cv::Mat& truth_alpha) {
  Scores s;
  const cv::Mat truth = truth_alpha >= 0.5f;
  s.iou = double(cv::countNonZero(truth & matte.mask)) / cv::countNonZero(truth | matte.mask);
  // Mean distance of the mask's boundary pixels to the true boundary.
  auto boundary = [](const cv::Mat& mask) {
    cv::Mat eroded;
    cv::erode(mask, eroded, cv::Mat());
    return mask & ~eroded;
  };
  cv::Mat to_truth;
  cv::distanceTransform(~boundary(truth), to_truth, cv::DIST_L2, 3);
  s.boundary_px = cv::mean(to_truth, boundary(matte.mask))[0];
  cv::Mat alpha;
  matte.alpha.convertTo(alpha, CV_32F, 1.0 / 255);
  const cv::Mat error = cv::abs(alpha - truth_alpha);
  s.alpha_error = cv::mean(error)[0];
  cv::Mat band = (truth_alpha > 0.01f) & (truth_alpha < 0.99f);
  cv::dilate(band, band, cv::Mat(), {-1, -1}, 2);
  s.band_alpha_error = cv::mean(error, band)[0];
  return s;
}

// A picture for a person to look at: image, alpha, truth, despilled.
void MaybeWritePicture(const std::string& name, const Composite& c, const Matte& m) {
  const char* dir = std::getenv("D3P_TEST_PICTURES");
  if (!dir) return;
  cv::Mat truth8, a3, t3, row;
  c.alpha.convertTo(truth8, CV_8U, 255);
  cv::cvtColor(m.alpha, a3, cv::COLOR_GRAY2BGR);
  cv::cvtColor(truth8, t3, cv::COLOR_GRAY2BGR);
  cv::hconcat(std::vector<cv::Mat>{c.image, a3, t3, m.despilled}, row);
  cv::imwrite((std::filesystem::path(dir) / (name + ".png")).string(), row);
}

class GreenScreen : public ::testing::Test {
 protected:
  void SetUp() override {
    photo_ = cv::imread((kOpencvData / "basketball1.png").string());
    if (photo_.empty())
      GTEST_SKIP() << "needs " << (kOpencvData / "basketball1.png") << " (Debian's opencv-doc)";
  }
  cv::Mat photo_;
  Figure figure_ = DrawFigure();
};

TEST_F(GreenScreen, TheKeyFromTheBorderMatchesTheEmptyPlate) {
  const Composite c = Compose(photo_, figure_, 0, 1);
  const KeyColour border = LearnKeyFromBorder(c.image);
  cv::Mat plate;
  Plate(2).convertTo(plate, CV_8UC3);
  const KeyColour from_plate = LearnKeyFromPlates(std::span<const cv::Mat>(&plate, 1));
  std::printf("border: %s\nplate: %s\n", border.Describe().c_str(), from_plate.Describe().c_str());
  EXPECT_LT((border.chroma - from_plate.chroma).norm(), 3.0);
  EXPECT_LT(border.spread, 6.0);
  // Green: Cb and Cr both well below neutral.
  EXPECT_LT(border.chroma.x(), -20);
  EXPECT_LT(border.chroma.y(), -20);
}

TEST_F(GreenScreen, APhotoCompositeIsSegmentedToItsTrueAlpha) {
  cv::Mat baboon = cv::imread((kOpencvData / "baboon.jpg").string());
  ASSERT_FALSE(baboon.empty());
  // The mandrill's face (red, blue, yellow); the olive fur around it is green
  // enough to be keyed, as green clothing would be.
  baboon = baboon(cv::Rect(128, 200, 256, 312)).clone();
  for (int blur : {0, 9, 100, 109}) {
    // 0 and 9 px of motion blur on the people photo, then on the mandrill's face.
    const cv::Mat& photo = blur < 100 ? photo_ : baboon;
    const Composite c = Compose(photo, figure_, blur % 100, 3 + blur);
    const Matte m = PullMatte(c.image, LearnKeyFromBorder(c.image));
    const Scores s = Score(m, c.alpha);
    std::printf(
        "%s, motion blur %d px: IoU %.4f, boundary error %.2f px, alpha error %.4f (edge band "
        "%.3f); "
        "%d components kept, %d dropped, %d holes filled\n",
        blur < 100 ? "basketball1.png" : "baboon.jpg's face", blur % 100, s.iou, s.boundary_px,
        s.alpha_error, s.band_alpha_error, m.components, m.dropped_components, m.holes_filled);
    MaybeWritePicture("green_screen_blur" + std::to_string(blur), c, m);
    EXPECT_GE(s.iou, 0.97) << blur;
    EXPECT_LE(s.boundary_px, 2.0) << blur;
    EXPECT_LE(s.band_alpha_error, 0.2) << blur;
    EXPECT_EQ(m.components, 1) << blur;
    // The fingers are kept, the hole between arm and torso stays open.
    const cv::Mat truth = c.alpha >= 0.5f;
    EXPECT_GE(cv::countNonZero(m.mask(figure_.fingers) & truth(figure_.fingers)),
              0.85 * cv::countNonZero(truth(figure_.fingers)))
        << blur;
    const cv::Mat hole = ~truth(figure_.hole);
    EXPECT_GE(cv::countNonZero(~m.mask(figure_.hole) & hole), 0.9 * cv::countNonZero(hole)) << blur;
  }
}

TEST_F(GreenScreen, DespillTakesTheGreenCastOffTheActor) {
  const Composite c = Compose(photo_, figure_, 0, 5);
  const Matte m = PullMatte(c.image, LearnKeyFromBorder(c.image));
  const cv::Mat inside = c.alpha >= 0.99f;
  auto excess = [&](const cv::Mat& image) {
    double sum = 0;
    int n = 0;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        if (!inside.at<unsigned char>(y, x)) continue;
        const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
        sum += std::max(0, int(p[1]) - std::max(int(p[0]), int(p[2])));
        ++n;
      }
    }
    return sum / n;
  };
  const double before = excess(c.image), after = excess(m.despilled);
  std::printf("green above max(red, blue) on the actor: %.2f before, %.2f after\n", before, after);
  EXPECT_GT(before, 1.0);
  EXPECT_EQ(after, 0.0);
}

TEST(GreenScreenInput, BadImagesAndOptionsAreErrors) {
  const cv::Mat grey(10, 10, CV_8U, cv::Scalar(0));
  EXPECT_THROW(LearnKeyFromBorder(cv::Mat()), Error);
  EXPECT_THROW(LearnKeyFromBorder(grey), Error);
  EXPECT_THROW(PullMatte(cv::Mat(10, 10, CV_8UC3), KeyColour{}), Error);  // key never learnt
  GreenScreenOptions bad;
  bad.border_share = 0.7;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("border_share"), std::string::npos);
  EXPECT_THROW(LearnKeyFromPlates({}), Error);
}

}  // namespace
}  // namespace d3p
