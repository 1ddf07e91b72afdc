#pragma once

// Green-screen segmentation of one camera image: the screen's key colour
// learnt from the studio (a background plate of the empty studio, else the
// image's border), a chroma distance that shading does not change (YCbCr
// chroma scaled to the key's luma), a soft alpha whose band adapts to the
// nearby foreground's colour, despill of the green cast, and cleanup
// (speckles opened away, small components dropped, small holes filled).
// docs/studio_pipeline.md#segmentation describes each step and its options.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>
#include <string>

namespace d3p {

// The screen's colour: normalised chroma (Cb − 128, Cr − 128 scaled to the
// key's luma, on the 0–255 scale) with its robust spread.
struct KeyColour {
  Eigen::Vector2d chroma = Eigen::Vector2d::Zero();
  double luma = 0;    // median luma of the samples (0–255)
  double spread = 0;  // robust 1σ of the samples' chroma distance to `chroma`
  int samples = 0;
  std::string Describe() const;
};

struct GreenScreenOptions {
  // Without a plate: the band of the image's border sampled for the key
  // (share of the smaller side); the actor must not fill it.
  double border_share = 0.05;
  // Alpha is 0 within key_sigmas spreads (at least min_key_distance) of the
  // key, 1 at the distance of the foreground around the pixel (its mean over
  // a window of foreground_radius_px), linear between.
  double key_sigmas = 5;
  double min_key_distance = 12;
  double foreground_distance = 40;  // "definitely foreground" beyond this chroma distance
  int foreground_radius_px = 6;
  bool despill = true;  // green above max(red, blue) on the actor is cut back to it
  // Cleanup of the mask (alpha ≥ 0.5): an opening of this radius, then
  // components below min_component_share of the largest dropped, then holes
  // smaller than max_hole_share of the image filled.
  int open_radius_px = 1;
  double min_component_share = 0.05;
  double max_hole_share = 0.0005;

  bool Check(std::string* why) const;
};

// The key from the border band of one image (the screen must fill most of
// it: the samples nearest the border band's dominant chroma are used).
KeyColour LearnKeyFromBorder(const cv::Mat& bgr, const GreenScreenOptions& options = {});
// The key from plates of the empty studio (every pixel of every plate).
KeyColour LearnKeyFromPlates(std::span<const cv::Mat> plates);

struct Matte {
  cv::Mat alpha;       // CV_8U, 0 background .. 255 foreground, after cleanup
  cv::Mat mask;        // CV_8U, 0 or 255: alpha ≥ 128
  cv::Mat despilled;   // BGR, the image with the green cast removed (empty unless despill)
  int components = 0;  // foreground components kept
  int dropped_components = 0;
  int holes_filled = 0;
};

// Segments an 8-bit BGR image. Throws d3p::Error on an empty or non-BGR image.
Matte PullMatte(const cv::Mat& bgr, const KeyColour& key, const GreenScreenOptions& options = {});

}  // namespace d3p
