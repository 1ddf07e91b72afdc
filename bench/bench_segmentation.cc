// Green-screen segmentation of one 1920x1200 camera frame (a shaded green
// plate with noise and a textured standing figure), against the naive keyer
// in the same run: HSV conversion and a hue range (cv::inRange), no alpha,
// no cleanup.

#include <opencv2/imgproc.hpp>

#include "bench/bench_main.h"
#include "segmentation/green_screen.h"

namespace {

constexpr unsigned kSeed = 7;

cv::Mat Frame() {
  const int w = 1920, h = 1200;
  cv::Mat frame(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y) {
    const double light = 1.05 - 0.35 * y / h;
    for (int x = 0; x < w; ++x)
      frame.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<uchar>(55 * light), cv::saturate_cast<uchar>(175 * light),
                    cv::saturate_cast<uchar>(70 * light));
  }
  cv::Mat figure(h, w, CV_8U, cv::Scalar(0));
  cv::circle(figure, {960, 220}, 76, 255, cv::FILLED, cv::LINE_AA);
  cv::ellipse(figure, {960, 540}, {140, 240}, 0, 0, 360, 255, cv::FILLED);
  cv::line(figure, {840, 380}, {600, 600}, 255, 52);
  cv::line(figure, {1080, 380}, {1400, 460}, 255, 52);
  cv::line(figure, {900, 740}, {860, 1120}, 255, 68);
  cv::line(figure, {1020, 740}, {1080, 1120}, 255, 68);
  cv::Mat texture(h, w, CV_8UC3);
  cv::RNG rng(kSeed);
  rng.fill(texture, cv::RNG::UNIFORM, cv::Scalar(60, 20, 120), cv::Scalar(200, 120, 255));
  cv::GaussianBlur(texture, texture, {9, 9}, 3);
  texture.copyTo(frame, figure);
  cv::Mat noise(h, w, CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat noisy;
  frame.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(frame, CV_8UC3);
  return frame;
}

const cv::Mat& TheFrame() {
  static const cv::Mat frame = Frame();
  return frame;
}

// Arg: OpenCV's threads (1: one core; 0: all of them).
void BM_PullMatte(benchmark::State& state) {
  const cv::Mat& frame = TheFrame();
  const d3p::KeyColour key = d3p::LearnKeyFromBorder(frame);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)) == 1 ? 1 : -1);
  for (auto _ : state) benchmark::DoNotOptimize(d3p::PullMatte(frame, key));
  cv::setNumThreads(threads);
  state.SetItemsProcessed(state.iterations());
}

void BM_LearnKeyFromBorder(benchmark::State& state) {
  const cv::Mat& frame = TheFrame();
  for (auto _ : state) benchmark::DoNotOptimize(d3p::LearnKeyFromBorder(frame));
  state.SetItemsProcessed(state.iterations());
}

// On one core, as BM_PullMatte/1.
void BM_HsvInRangeBaseline(benchmark::State& state) {
  const cv::Mat& frame = TheFrame();
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::Mat hsv, mask;
  for (auto _ : state) {
    cv::cvtColor(frame, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(40, 60, 40), cv::Scalar(85, 255, 255), mask);
    benchmark::DoNotOptimize(mask.data);
  }
  cv::setNumThreads(threads);
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_PullMatte)->Arg(1)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LearnKeyFromBorder)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HsvInRangeBaseline)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  return d3p::bench::RunBenchmarks(argc, argv, kSeed, "one 1920x1200 frame",
                                   "BM_PullMatte/1/real_time:BM_HsvInRangeBaseline/real_time");
}
