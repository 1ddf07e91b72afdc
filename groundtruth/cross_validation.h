#pragma once

// Multi-view cross-validation of one joint's 2D detections (the Deep3DPose
// rule, generalised to N cameras). For each pair of views the joint is
// triangulated and reprojected into the others; a view whose detection lies
// within the threshold (18 px) of the reprojection agrees with the pair.
// The largest set of mutually consistent views wins:
// - all cameras agree: status all_views (the paper's "all four consistent");
// - at least three agree: subset (the paper's "any three consistent views");
// - otherwise the pair whose triangulation lies closest to the previous
//   frame's joint: previous_frame (TriangulateSequence's backward pass also
//   offers the next frame's joint);
// - otherwise, without a previous joint, where exactly one pair's rays meet
//   within the threshold (the other views' detections were below the
//   confidence gate, or contradict it and each other): two_views;
// - otherwise missing.
// With two cameras nothing can be cross-checked: two detections give all_views.
// The chosen views are triangulated together (DLT, then refined through the
// distortion model) and every detected view's reprojection error is recorded.
// docs/triangulation.md has the rule, its ties and its limits.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "groundtruth/triangulation.h"

namespace d3p {

struct CrossValidationOptions {
  double threshold_px =
      18;  // a view agrees when its detection lies within this of the reprojection
  // The previous-frame fallback uses a pair only when its point lies within
  // this of the previous frame's joint (m); the paper takes the closest pair
  // however far: set it to infinity for that.
  double max_previous_distance_m = 0.25;
  bool two_views = true;  // accept a lone consistent pair (status two_views)

  bool Check(std::string* why) const;
};

enum class JointStatus {
  kAllViews,
  kSubset,
  kPreviousFrame,  // the pair nearest a neighbouring frame's joint
  kTwoViews,       // the only pair of views that agree
  kInterpolated,
  kMissing
};
// "all_views", "subset", "previous_frame", "two_views", "interpolated", "missing".
std::string_view JointStatusName(JointStatus status);
std::optional<JointStatus> ParseJointStatus(std::string_view name);
inline constexpr int kNumJointStatuses = 6;

inline constexpr int kMaxViews = 32;  // views are kept as bits of a 32-bit mask
using ViewMask = std::uint32_t;

struct JointEstimate {
  JointStatus status = JointStatus::kMissing;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       // world (m), unless missing
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // m²
  ViewMask views_used = 0;                               // bit v: view v's detection was used
  ViewMask views_detected = 0;                           // bit v: view v had a detection
  // Per view: the detection's distance to the reprojected point (px); NaN
  // where the view has no detection or the joint is missing.
  std::vector<double> reprojection_error_px;
  // Why a joint with detections is missing: the geometry of its best view set
  // (ok when no view set was consistent and no previous joint was near).
  TriangulationStatus geometry = TriangulationStatus::kOk;
  bool valid() const { return status != JointStatus::kMissing; }
  int num_views_used() const;
};

// A pair of views whose rays meet within the threshold, with the views that
// agree with its point (the pair's own included).
struct AgreeingPair {
  ViewMask views = 0;
  int count = 0;
  double error_px = 0;  // summed over the agreeing views
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

// Cross-validates and triangulates one joint; `detections` holds at most one
// ray per view (those above the confidence threshold). Allocation-free after
// the first calls on a thread, apart from the returned vector.
class CrossValidator {
 public:
  // `triangulator` must outlive the validator.
  CrossValidator(const Triangulator& triangulator, const CrossValidationOptions& options = {});

  JointEstimate Estimate(std::span<const ViewRay> detections,
                         const std::optional<Eigen::Vector3d>& previous) const;
  // The same into `out` (its vector reused).
  void Estimate(std::span<const ViewRay> detections, const std::optional<Eigen::Vector3d>& previous,
                JointEstimate* out) const;

  // Every pair of views whose rays meet within the threshold, into `pairs`
  // (reused); `failure` is the last degenerate pair's geometry, if any.
  void AgreeingPairs(std::span<const ViewRay> detections, std::vector<AgreeingPair>* pairs,
                     TriangulationStatus* failure = nullptr) const;
  // The views of `views` triangulated together, as `status` (missing with
  // the geometry where that fails; status missing: nothing triangulated).
  void EstimateFromViews(std::span<const ViewRay> detections, ViewMask views, JointStatus status,
                         JointEstimate* out) const;

  const Triangulator& triangulator() const { return triangulator_; }
  const CrossValidationOptions& options() const { return options_; }

 private:
  const Triangulator& triangulator_;
  CrossValidationOptions options_;
};

// Every view's detection triangulated together, without any check (the
// baseline the cross-validation is compared with).
JointEstimate AllViewsDlt(const Triangulator& triangulator, std::span<const ViewRay> detections);

}  // namespace d3p
