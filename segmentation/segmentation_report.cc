#include "segmentation/segmentation_report.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace d3p {

bool SegmentationFlagOptions::Check(std::string* why) const {
  if (!(max_area_change > 0)) {
    if (why) *why = "max_area_change must be positive, got " + FormatDouble(max_area_change);
    return false;
  }
  if (!(min_iou_previous >= 0 && min_iou_previous <= 1)) {
    if (why) *why = "min_iou_previous must be in [0, 1], got " + FormatDouble(min_iou_previous);
    return false;
  }
  return true;
}

void CompareWithPrevious(const cv::Mat& mask, const cv::Mat& previous_mask,
                         const SegmentationFlagOptions& options, FrameSegmentation* current) {
  current->area = cv::countNonZero(mask);
  current->flag.clear();
  if (current->area == 0) {
    current->flag = "no foreground";
  } else if (current->components > 1) {
    current->flag = std::to_string(current->components) + " components";
  }
  if (previous_mask.empty()) return;
  D3P_REQUIRE(previous_mask.size() == mask.size())
      << "frame " << current->frame << " of " << current->camera << ": " << mask.cols << "x"
      << mask.rows << ", the frame before " << previous_mask.cols << "x" << previous_mask.rows;
  const int before = cv::countNonZero(previous_mask);
  const int both = cv::countNonZero(mask & previous_mask),
            either = cv::countNonZero(mask | previous_mask);
  current->iou_previous = either ? static_cast<double>(both) / either : 1.0;
  current->area_change = before ? std::abs(current->area - before) / static_cast<double>(before)
                                : (current->area ? 1 : 0);
  if (!current->flag.empty()) return;
  if (current->area_change > options.max_area_change) {
    current->flag =
        "area changed by " + std::to_string(std::lround(100 * current->area_change)) + "%";
  } else if (current->iou_previous < options.min_iou_previous) {
    current->flag = "IoU with the frame before " + FormatDouble(current->iou_previous);
  }
}

cv::Mat ContactSheet(const std::vector<std::vector<SheetCell>>& rows, int thumbnail_width) {
  D3P_REQUIRE(thumbnail_width >= 32) << "contact sheet: thumbnails of " << thumbnail_width << " px";
  size_t columns = 0;
  int cell_height = 0;
  for (const auto& row : rows) {
    columns = std::max(columns, row.size());
    for (const SheetCell& c : row) {
      D3P_REQUIRE(!c.image.empty() && c.image.type() == CV_8UC3 && c.alpha.size() == c.image.size())
          << "contact sheet: cell " << c.label << " needs a BGR image and an alpha of its size";
      cell_height = std::max(cell_height, thumbnail_width * c.image.rows / c.image.cols);
    }
  }
  const int label_height = 22, cell_width = 2 * thumbnail_width + 8;
  cv::Mat sheet(std::max<int>(1, static_cast<int>(rows.size())) * (cell_height + label_height + 8),
                std::max<int>(1, static_cast<int>(columns)) * (cell_width + 8), CV_8UC3,
                cv::Scalar(255, 255, 255));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < rows[r].size(); ++c) {
      const SheetCell& cell = rows[r][c];
      const int height = thumbnail_width * cell.image.rows / cell.image.cols;
      cv::Mat image, alpha, alpha3;
      cv::resize(cell.image, image, {thumbnail_width, height}, 0, 0, cv::INTER_AREA);
      cv::resize(cell.alpha, alpha, {thumbnail_width, height}, 0, 0, cv::INTER_AREA);
      std::vector<std::vector<cv::Point>> outline;
      cv::findContours(alpha >= 128, outline, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
      cv::drawContours(image, outline, -1, cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
      cv::cvtColor(alpha, alpha3, cv::COLOR_GRAY2BGR);
      const int x = static_cast<int>(c) * (cell_width + 8) + 4,
                y = static_cast<int>(r) * (cell_height + label_height + 8) + 4;
      cv::putText(sheet, cell.label, {x, y + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      image.copyTo(sheet(cv::Rect(x, y + label_height, thumbnail_width, height)));
      alpha3.copyTo(
          sheet(cv::Rect(x + thumbnail_width + 8, y + label_height, thumbnail_width, height)));
    }
  }
  return sheet;
}

}  // namespace d3p
