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
#include "tests/segmentation/green_composite.h"

namespace d3p {
namespace {

using test::Compose;
using test::Composite;
using test::DrawFigure;
using test::Figure;
using test::kOpencvData;
using test::Plate;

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
