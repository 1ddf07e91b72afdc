#pragma once

// What a segmentation run reports per camera and frame (mask area,
// components, change against the camera's previous frame, flags), and the
// contact sheet PNG a person looks at.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "segmentation/green_screen.h"

namespace d3p {

struct SegmentationFlagOptions {
  double max_area_change = 0.25;  // flagged when the area changes by more than this share
  double min_iou_previous = 0.5;  // … or the mask overlaps the previous frame's less than this

  bool Check(std::string* why) const;
};

struct FrameSegmentation {
  std::string camera;
  int64_t frame = 0;
  int area = 0;        // foreground pixels
  int components = 0;  // kept
  int holes_filled = 0;
  double area_change = 0;   // against the camera's previous frame (share; 0 for the first)
  double iou_previous = 1;  // mask IoU with the camera's previous frame
  std::string flag;         // empty, or why the frame wants a look
};

// Fills the change and flag fields of `current` from the camera's previous mask (empty: none).
void CompareWithPrevious(const cv::Mat& mask, const cv::Mat& previous_mask,
                         const SegmentationFlagOptions& options, FrameSegmentation* current);

// One row per camera: thumbnails of the image with the mask's outline (magenta)
// and the alpha beside; `images` and `mattes` by camera, then frame.
struct SheetCell {
  std::string label;
  cv::Mat image;  // BGR
  cv::Mat alpha;  // CV_8U
};
cv::Mat ContactSheet(const std::vector<std::vector<SheetCell>>& rows, int thumbnail_width = 320);

}  // namespace d3p
