#include "groundtruth/joints3d.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "core/error.h"

namespace d3p {
namespace {

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

// Left/right keypoint pairs of each swap group (COCO-18 order).
constexpr std::array<std::array<int, 2>, 3> kArmPairs = {{{2, 5}, {3, 6}, {4, 7}}};
constexpr std::array<std::array<int, 2>, 3> kLegPairs = {{{8, 11}, {9, 12}, {10, 13}}};
constexpr std::array<std::array<int, 2>, 2> kFacePairs = {{{14, 15}, {16, 17}}};

template <size_t N>
int Partner(int keypoint, const std::array<std::array<int, 2>, N>& pairs) {
  for (const auto& [l, r] : pairs) {
    if (keypoint == l) return r;
    if (keypoint == r) return l;
  }
  return -1;
}

}  // namespace

bool PersonOptions::Check(std::string* why) const {
  if (!(gate_px > 0))
    return Fail(why, "person.gate_px must be positive, got " + FormatDouble(gate_px));
  if (max_lost_frames < 0)
    return Fail(
        why, "person.max_lost_frames must be non-negative, got " + std::to_string(max_lost_frames));
  if (min_joints < 1 || min_joints > kNumKeypoints)
    return Fail(why, "person.min_joints must be in [1, 18], got " + std::to_string(min_joints));
  if (!near_xy.allFinite()) return Fail(why, "person.near_xy must be finite");
  return true;
}

bool RepairOptions::Check(std::string* why) const {
  if (!(swap_ratio > 0 && swap_ratio <= 1))
    return Fail(why, "repair.swap_ratio must be in (0, 1], got " + FormatDouble(swap_ratio));
  if (max_gap_frames < 0)
    return Fail(
        why, "repair.max_gap_frames must be non-negative, got " + std::to_string(max_gap_frames));
  return true;
}

bool Joints3dOptions::Check(std::string* why) const {
  if (!cross_validation.Check(why) || !triangulation.Check(why) || !person.Check(why) ||
      !repair.Check(why))
    return false;
  if (!(min_confidence >= 0 && min_confidence <= 1))
    return Fail(why, "min_confidence must be in [0, 1], got " + FormatDouble(min_confidence));
  if (!(detection_sigma_px > 0))
    return Fail(why,
                "detection_sigma_px must be positive, got " + FormatDouble(detection_sigma_px));
  if (!(track_step_m > 0))
    return Fail(why, "track_step_m must be positive, got " + FormatDouble(track_step_m));
  if (max_previous_age_frames < 1)
    return Fail(why, "max_previous_age_frames must be at least 1, got " +
                         std::to_string(max_previous_age_frames));
  return true;
}

int SwappedKeypoint(int keypoint, unsigned char groups) {
  int p = -1;
  if ((groups & kSwapArms) && (p = Partner(keypoint, kArmPairs)) >= 0) return p;
  if ((groups & kSwapLegs) && (p = Partner(keypoint, kLegPairs)) >= 0) return p;
  if ((groups & kSwapFace) && (p = Partner(keypoint, kFacePairs)) >= 0) return p;
  return keypoint;
}

Keypoints18 SwapLeftRight(const Keypoints18& keypoints, unsigned char groups) {
  Keypoints18 out;
  for (int k = 0; k < kNumKeypoints; ++k) out[k] = keypoints[SwappedKeypoint(k, groups)];
  return out;
}

std::vector<int> SwapGroupKeypoints(unsigned char group) {
  std::vector<int> out;
  auto add = [&](const auto& pairs) {
    for (const auto& [l, r] : pairs) {
      out.push_back(l);
      out.push_back(r);
    }
  };
  if (group & kSwapArms) add(kArmPairs);
  if (group & kSwapLegs) add(kLegPairs);
  if (group & kSwapFace) add(kFacePairs);
  return out;
}

Joints3dSummary Summarize(const std::vector<FrameJoints>& frames) {
  Joints3dSummary s;
  s.frames = static_cast<int>(frames.size());
  for (const FrameJoints& f : frames) {
    for (unsigned char g : f.swapped) s.swaps_repaired += g != 0;
  }
  for (int k = 0; k < kNumKeypoints; ++k) {
    Joints3dSummary::Joint& joint = s.joints[k];
    std::vector<double> errors;
    double sigma = 0;
    int measured = 0;
    for (const FrameJoints& f : frames) {
      const JointEstimate& j = f.joints[k];
      joint.share[static_cast<int>(j.status)] += 1;
      if (!j.valid() || j.status == JointStatus::kInterpolated) continue;
      for (size_t v = 0; v < j.reprojection_error_px.size(); ++v) {
        if (j.views_used >> v & 1) errors.push_back(j.reprojection_error_px[v]);
      }
      sigma += std::sqrt(std::max(
          0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(j.covariance, Eigen::EigenvaluesOnly)
                   .eigenvalues()
                   .maxCoeff()));
      ++measured;
    }
    for (double& x : joint.share) x /= std::max(1, s.frames);
    if (!errors.empty()) {
      double sum = 0;
      for (double e : errors) sum += e;
      joint.mean_error_px = sum / static_cast<double>(errors.size());
      const auto p95 =
          errors.begin() +
          static_cast<std::ptrdiff_t>(std::ceil(0.95 * static_cast<double>(errors.size())) - 1);
      std::nth_element(errors.begin(), p95, errors.end());
      joint.p95_error_px = *p95;
    }
    if (measured) joint.mean_sigma_mm = 1000 * sigma / measured;
  }
  return s;
}

std::string Joints3dSummary::BriefReport() const {
  std::ostringstream o;
  o << frames << " frames, " << swaps_repaired << " view-frames with a left/right swap repaired\n";
  o << std::left << std::setw(16) << "joint" << std::right;
  for (int st = 0; st < kNumJointStatuses; ++st)
    o << std::setw(15) << JointStatusName(static_cast<JointStatus>(st));
  o << std::setw(11) << "available" << std::setw(11) << "mean px" << std::setw(9) << "p95 px"
    << std::setw(11) << "sigma mm"
    << "\n";
  o << std::fixed;
  for (int k = 0; k < kNumKeypoints; ++k) {
    const Joint& j = joints[k];
    o << std::left << std::setw(16) << KeypointNames()[k] << std::right;
    for (double share : j.share) o << std::setw(14) << std::setprecision(1) << 100 * share << "%";
    const double available = 1 - j.share[static_cast<int>(JointStatus::kMissing)];
    o << std::setw(10) << std::setprecision(1) << 100 * available << "%";
    o << std::setw(11) << std::setprecision(2) << j.mean_error_px << std::setw(9) << j.p95_error_px
      << std::setw(11) << j.mean_sigma_mm << "\n";
  }
  return o.str();
}

}  // namespace d3p
