#include "groundtruth/triangulation_plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/image_files.h"

namespace d3p {
namespace fs = std::filesystem;

void WriteTriangulationPlot(const fs::path& path, const std::vector<FrameJoints>& frames,
                            double threshold_px) {
  const int left = 130, right = 20, top = 40, panel = 260, gap = 40, row = 14;
  const int plot_width = std::clamp(static_cast<int>(frames.size()) * 3, 600, 1800);
  const int width = left + plot_width + right,
            height = top + panel + gap + kNumKeypoints * row + 40;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t n = std::max<size_t>(frames.size(), 1);
  auto x_of = [&](size_t i) {
    return left + static_cast<int>((i + 0.5) * plot_width / static_cast<double>(n));
  };
  // Mean and max reprojection error of the views used, per frame.
  std::vector<double> mean(frames.size(), NAN), worst(frames.size(), NAN);
  double top_error = 1.5 * threshold_px;
  for (size_t i = 0; i < frames.size(); ++i) {
    double sum = 0, max = 0;
    int count = 0;
    for (const JointEstimate& j : frames[i].joints) {
      for (size_t v = 0; v < j.reprojection_error_px.size(); ++v) {
        if (!(j.views_used >> v & 1)) continue;
        sum += j.reprojection_error_px[v];
        max = std::max(max, j.reprojection_error_px[v]);
        ++count;
      }
    }
    if (count) {
      mean[i] = sum / count;
      worst[i] = max;
      top_error = std::max(top_error, max);
    }
  }
  auto y_of = [&](double e) {
    return top + panel - static_cast<int>(std::min(e, top_error) / top_error * panel);
  };
  const cv::Scalar black(0, 0, 0), grey(170, 170, 170);
  cv::rectangle(image, {left, top}, {left + plot_width, top + panel}, grey);
  cv::line(image, {left, y_of(threshold_px)}, {left + plot_width, y_of(threshold_px)},
           cv::Scalar(120, 120, 255), 1, cv::LINE_AA);
  auto polyline = [&](const std::vector<double>& values, const cv::Scalar& colour) {
    for (size_t i = 1; i < values.size(); ++i) {
      if (std::isnan(values[i - 1]) || std::isnan(values[i])) continue;
      cv::line(image, {x_of(i - 1), y_of(values[i - 1])}, {x_of(i), y_of(values[i])}, colour, 1,
               cv::LINE_AA);
    }
  };
  polyline(worst, cv::Scalar(90, 90, 220));
  polyline(mean, cv::Scalar(180, 90, 20));
  auto text = [&](const std::string& s, cv::Point at, double scale = 0.42,
                  const cv::Scalar& colour = cv::Scalar(0, 0, 0)) {
    cv::putText(image, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  };
  char label[64];
  std::snprintf(label, sizeof(label), "%.0f px", top_error);
  text(label, {left - 60, top + 10});
  text("0 px", {left - 40, top + panel});
  std::snprintf(label, sizeof(label), "%.0f px threshold", threshold_px);
  text(label, {left + plot_width - 150, y_of(threshold_px) - 4}, 0.42, cv::Scalar(120, 120, 255));
  text("reprojection error of the views used: mean (blue), max (red)", {left, top - 12}, 0.5);
  // Status strip.
  const cv::Scalar colours[kNumJointStatuses] = {cv::Scalar(80, 170, 60),  cv::Scalar(80, 210, 200),
                                                 cv::Scalar(40, 140, 250), cv::Scalar(190, 90, 190),
                                                 cv::Scalar(220, 150, 60), cv::Scalar(60, 60, 200)};
  const int strip = top + panel + gap;
  for (int k = 0; k < kNumKeypoints; ++k) {
    text(std::string(KeypointNames()[k]), {8, strip + k * row + row - 3}, 0.38);
    for (size_t i = 0; i < frames.size(); ++i) {
      const int x0 = left + static_cast<int>(i * plot_width / static_cast<double>(n)),
                x1 = left + static_cast<int>((i + 1) * plot_width / static_cast<double>(n));
      cv::rectangle(image, {x0, strip + k * row}, {std::max(x0, x1 - 1), strip + (k + 1) * row - 2},
                    colours[static_cast<int>(frames[i].joints[k].status)], cv::FILLED);
    }
  }
  // Each legend entry as wide as its name.
  int legend = left;
  for (int s = 0; s < kNumJointStatuses; ++s) {
    const std::string name(JointStatusName(static_cast<JointStatus>(s)));
    cv::rectangle(image, {legend, strip - 22}, {legend + 12, strip - 10}, colours[s], cv::FILLED);
    text(name, {legend + 16, strip - 11}, 0.4);
    int baseline = 0;
    legend += 16 + cv::getTextSize(name, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &baseline).width + 14;
  }
  if (!frames.empty()) {
    text("frame " + std::to_string(frames.front().frame), {left, height - 12}, 0.4);
    const std::string last = "frame " + std::to_string(frames.back().frame);
    text(last, {left + plot_width - 8 * static_cast<int>(last.size()), height - 12}, 0.4);
  }
  WritePng(path, image);
}

}  // namespace d3p
