#include "groundtruth/cross_validation.h"

#include <bit>
#include <cmath>
#include <limits>

#include "core/enum_names.h"
#include "core/error.h"

namespace d3p {

bool CrossValidationOptions::Check(std::string* why) const {
  if (!(threshold_px > 0)) {
    if (why) *why = "threshold_px must be positive, got " + FormatDouble(threshold_px);
    return false;
  }
  if (!(max_previous_distance_m >= 0)) {
    if (why)
      *why = "max_previous_distance_m must be non-negative, got " +
             FormatDouble(max_previous_distance_m);
    return false;
  }
  return true;
}

namespace {
constexpr EnumNames<JointStatus, kNumJointStatuses> kJointStatusNames{
    {{{JointStatus::kAllViews, "all_views"},
      {JointStatus::kSubset, "subset"},
      {JointStatus::kPreviousFrame, "previous_frame"},
      {JointStatus::kTwoViews, "two_views"},
      {JointStatus::kInterpolated, "interpolated"},
      {JointStatus::kMissing, "missing"}}}};
}  // namespace

std::string_view JointStatusName(JointStatus status) { return kJointStatusNames.Name(status); }

std::optional<JointStatus> ParseJointStatus(std::string_view name) {
  return kJointStatusNames.Parse(name);
}

int JointEstimate::num_views_used() const { return std::popcount(views_used); }

CrossValidator::CrossValidator(const Triangulator& triangulator,
                               const CrossValidationOptions& options)
    : triangulator_(triangulator), options_(options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "cross-validation options: " << why;
  D3P_REQUIRE(triangulator.num_views() <= kMaxViews)
      << triangulator.num_views() << " cameras; at most " << kMaxViews;
}

JointEstimate CrossValidator::Estimate(std::span<const ViewRay> detections,
                                       const std::optional<Eigen::Vector3d>& previous) const {
  JointEstimate out;
  Estimate(detections, previous, &out);
  return out;
}

namespace {

// Gathers the rays of `mask` into `rays`.
size_t RaysOf(std::span<const ViewRay> detections, ViewMask mask, ViewRay* rays) {
  size_t n = 0;
  for (const ViewRay& r : detections) {
    if (mask >> r.view & 1) rays[n++] = r;
  }
  return n;
}

// Fills the estimate from a triangulation of `mask`'s rays.
void Finish(const Triangulator& triangulator, std::span<const ViewRay> detections, ViewMask mask,
            JointStatus status, JointEstimate* out) {
  ViewRay rays[kMaxViews];
  const size_t n = RaysOf(detections, mask, rays);
  const TriangulatedPoint p = triangulator.Triangulate(std::span<const ViewRay>(rays, n));
  out->geometry = p.status;
  if (!p.ok()) return;
  out->status = status;
  out->point = p.point;
  out->covariance = p.covariance;
  out->views_used = mask;
  for (const ViewRay& r : detections)
    out->reprojection_error_px[r.view] = triangulator.ReprojectionError(r, p.point);
}

// Clears `out` for `detections`: missing, with their views and no errors.
void Reset(std::span<const ViewRay> detections, int num_cameras, JointEstimate* out) {
  out->status = JointStatus::kMissing;
  out->point.setZero();
  out->covariance.setZero();
  out->views_used = 0;
  out->views_detected = 0;
  out->geometry = TriangulationStatus::kOk;
  out->reprojection_error_px.assign(num_cameras, std::numeric_limits<double>::quiet_NaN());
  for (const ViewRay& r : detections) {
    D3P_REQUIRE(r.view >= 0 && r.view < num_cameras && !(out->views_detected >> r.view & 1))
        << "detection of view " << r.view << " (" << num_cameras
        << " cameras, one detection per view)";
    out->views_detected |= ViewMask{1} << r.view;
  }
}

}  // namespace

void CrossValidator::AgreeingPairs(std::span<const ViewRay> detections,
                                   std::vector<AgreeingPair>* pairs,
                                   TriangulationStatus* failure) const {
  pairs->clear();
  const double threshold = options_.threshold_px;
  const size_t n = detections.size();
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = a + 1; b < n; ++b) {
      const ViewRay two[2] = {detections[a], detections[b]};
      const TriangulatedPoint p = triangulator_.Linear(two);
      if (!p.ok()) {
        if (failure) *failure = p.status;
        continue;
      }
      const double ea = triangulator_.ReprojectionError(two[0], p.point),
                   eb = triangulator_.ReprojectionError(two[1], p.point);
      if (ea > threshold || eb > threshold) continue;  // the two rays themselves miss each other
      AgreeingPair pair{(ViewMask{1} << two[0].view) | (ViewMask{1} << two[1].view), 2, ea + eb,
                        p.point};
      for (size_t c = 0; c < n; ++c) {
        if (c == a || c == b) continue;
        const double e = triangulator_.ReprojectionError(detections[c], p.point);
        if (e <= threshold) {
          pair.views |= ViewMask{1} << detections[c].view;
          ++pair.count;
          pair.error_px += e;
        }
      }
      pairs->push_back(pair);
    }
  }
}

void CrossValidator::EstimateFromViews(std::span<const ViewRay> detections, ViewMask views,
                                       JointStatus status, JointEstimate* out) const {
  Reset(detections, triangulator_.num_views(), out);
  if (status != JointStatus::kMissing) Finish(triangulator_, detections, views, status, out);
}

void CrossValidator::Estimate(std::span<const ViewRay> detections,
                              const std::optional<Eigen::Vector3d>& previous,
                              JointEstimate* out) const {
  const int num_cameras = triangulator_.num_views();
  Reset(detections, num_cameras, out);
  const size_t n = detections.size();
  if (n < 2) {
    if (n == 1) out->geometry = TriangulationStatus::kTooFewViews;
    return;
  }
  thread_local std::vector<AgreeingPair> pairs;
  TriangulationStatus failure = TriangulationStatus::kOk;
  AgreeingPairs(detections, &pairs, &failure);
  // The largest agreeing set; among equals, the smallest summed error.
  const AgreeingPair* best = nullptr;
  for (const AgreeingPair& p : pairs) {
    if (!best || p.count > best->count || (p.count == best->count && p.error_px < best->error_px))
      best = &p;
  }
  if (best && (best->count >= 3 || num_cameras == 2)) {
    Finish(triangulator_, detections, best->views,
           best->count == num_cameras ? JointStatus::kAllViews : JointStatus::kSubset, out);
    return;
  }
  // No three views agree: the pair closest to the previous frame's joint.
  if (previous) {
    const AgreeingPair* closest = nullptr;
    double distance = std::numeric_limits<double>::infinity();
    for (const AgreeingPair& p : pairs) {
      const double d = (p.point - *previous).norm();
      if (d < distance) {
        distance = d;
        closest = &p;
      }
    }
    if (closest && distance <= options_.max_previous_distance_m) {
      // Only the pair itself: a third view that agreed would have made a set of three.
      Finish(triangulator_, detections, closest->views, JointStatus::kPreviousFrame, out);
      return;
    }
  }
  // No earlier joint (one that no pair lies near speaks against them all),
  // one pair agrees and no other pair contradicts it: two views.
  if (options_.two_views && !previous && pairs.size() == 1) {
    Finish(triangulator_, detections, pairs.front().views, JointStatus::kTwoViews, out);
    return;
  }
  out->geometry = pairs.empty() ? failure : TriangulationStatus::kOk;
}

JointEstimate AllViewsDlt(const Triangulator& triangulator, std::span<const ViewRay> detections) {
  JointEstimate out;
  out.reprojection_error_px.assign(triangulator.num_views(),
                                   std::numeric_limits<double>::quiet_NaN());
  for (const ViewRay& r : detections) out.views_detected |= ViewMask{1} << r.view;
  const TriangulatedPoint p = triangulator.Linear(detections);
  out.geometry = p.status;
  if (!p.ok()) return out;
  out.status = detections.size() == static_cast<size_t>(triangulator.num_views())
                   ? JointStatus::kAllViews
                   : JointStatus::kSubset;
  out.point = p.point;
  out.views_used = out.views_detected;
  for (const ViewRay& r : detections)
    out.reprojection_error_px[r.view] = triangulator.ReprojectionError(r, p.point);
  return out;
}

}  // namespace d3p
