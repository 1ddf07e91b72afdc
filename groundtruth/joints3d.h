#pragma once

// The studio's 3D joints from 2D detections in N calibrated views, frame by
// frame: the subject is picked out of each view's people (person
// association), each joint is cross-validated and triangulated
// (CrossValidator), left/right swaps of single views are repaired, and short
// gaps are interpolated afterwards. docs/triangulation.md describes each
// step, its options and what the statuses mean.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/keypoints.h"
#include "core/progress.h"
#include "groundtruth/cross_validation.h"

namespace d3p {

using Keypoints18 = std::array<Keypoint2D, kNumKeypoints>;

// One frame's detections: per camera, the people found in that view (any
// number, spurious ones included), in d3p's 18-keypoint order.
struct FrameDetections {
  int64_t frame = 0;
  std::vector<std::vector<Keypoints18>> views;
};

enum class PersonRule {
  kMostViews,  // the person seen consistently in most views, then with most agreeing joints
  kNearest,    // the person whose triangulated joints' centre lies nearest `near_xy` on the floor
};

struct PersonOptions {
  PersonRule rule = PersonRule::kMostViews;
  Eigen::Vector2d near_xy = Eigen::Vector2d::Zero();  // world floor point (m), for kNearest
  // A view's person follows the subject when the median distance of its
  // keypoints to the subject's reprojected joints is below this (pixels).
  double gate_px = 60;
  // After this many frames (by frame id) without the subject in at least two views, it is chosen
  // anew by the rule; joints older than that do not guide the following.
  int max_lost_frames = 10;
  // A person seen in several views needs this many joints triangulated from two views that agree.
  int min_joints = 5;

  bool Check(std::string* why) const;
};

struct RepairOptions {
  // Left/right swaps in one view: a limb group (arms, legs, face) is swapped
  // back when its swapped keypoints lie this much closer to the joints the
  // other views triangulate (swapped error < swap_ratio × original error).
  bool fix_swaps = true;
  double swap_ratio = 0.5;
  // Runs of missing frames up to this long, with a valid joint on both sides,
  // are filled by linear interpolation and flagged interpolated; longer gaps stay missing.
  int max_gap_frames = 5;

  bool Check(std::string* why) const;
};

struct Joints3dOptions {
  CrossValidationOptions cross_validation;
  TriangulationOptions triangulation;
  double min_confidence = 0.2;  // detections below are not used
  // 1σ noise of a detection of confidence 1 (pixels); σ = detection_sigma_px / √confidence.
  double detection_sigma_px = 2.0;
  // The previous-frame fallback looks back at most this many frames for the joint.
  int max_previous_age_frames = 2;
  // Frames where only pairs of views agree take the pair on the longest track
  // through the take (docs/triangulation.md); off, the forward pass's pair
  // nearest the previous frame's joint stays, as in the paper.
  bool track_pairs = true;
  // A track takes a pair whose point lies within this of its last, per frame
  // since (m; 0.1 m is 5 m/s at 50 fps: raise it for lower frame rates).
  double track_step_m = 0.1;
  PersonOptions person;
  RepairOptions repair;

  bool Check(std::string* why) const;
  // Whether a detection is used: detected, and at least min_confidence.
  bool Uses(const Keypoint2D& k) const {
    return k.confidence > 0 && k.confidence >= min_confidence;
  }
};

// Limb groups whose left and right keypoints a detector can swap.
enum SwapGroup : unsigned char { kSwapArms = 1, kSwapLegs = 2, kSwapFace = 4 };
inline constexpr int kNumSwapGroups = 3;
// The keypoint a swap of `group` exchanges with `keypoint` (itself when the group does not hold
// it).
int SwappedKeypoint(int keypoint, unsigned char groups);
// The keypoints of the groups (left and right of each pair, COCO-18 order).
std::vector<int> SwapGroupKeypoints(unsigned char groups);
// The keypoints with the groups' left and right exchanged.
Keypoints18 SwapLeftRight(const Keypoints18& keypoints, unsigned char groups);

struct FrameJoints {
  int64_t frame = 0;
  std::array<JointEstimate, kNumKeypoints> joints;
  std::vector<int> person;             // per view: the index of the detection used, −1 for none
  std::vector<unsigned char> swapped;  // per view: the SwapGroup bits repaired
};

// Runs association, cross-validation, swap repair and gap filling over a
// sequence (frames in time order). Throws d3p::Error when a frame's view
// count differs from the cameras'.
std::vector<FrameJoints> TriangulateSequence(const std::vector<Camera>& cameras,
                                             const std::vector<FrameDetections>& frames,
                                             const Joints3dOptions& options,
                                             const ProgressCallback& progress = {});

// Per joint: share of frames per status, reprojection error of the views used
// (mean and 95th percentile, px), and mean 3D uncertainty (√ of the
// covariance's largest eigenvalue, mm).
struct Joints3dSummary {
  struct Joint {
    std::array<double, kNumJointStatuses> share{};
    double mean_error_px = 0, p95_error_px = 0;
    double mean_sigma_mm = 0;
  };
  std::array<Joint, kNumKeypoints> joints;
  int frames = 0;
  int swaps_repaired = 0;           // view-frames with a swap repaired
  std::string BriefReport() const;  // a table, one row per joint
};
Joints3dSummary Summarize(const std::vector<FrameJoints>& frames);

}  // namespace d3p
