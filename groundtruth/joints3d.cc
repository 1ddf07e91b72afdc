#include "groundtruth/joints3d.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "groundtruth/person_association.h"
#include "groundtruth/point_tracks.h"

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

// The median (the mean of the middle two of an even count); the values are reordered.
double Median(std::vector<double>& values) {
  const size_t n = values.size(), mid = n / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (n % 2) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(),
                                          values.begin() + static_cast<std::ptrdiff_t>(mid)));
}

// The keypoints of a swap group.
std::vector<int> GroupKeypoints(unsigned char group) {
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

namespace {

class SequenceTriangulator {
 public:
  SequenceTriangulator(const std::vector<Camera>& cameras, const Joints3dOptions& options)
      : options_(options),
        triangulator_(cameras, options.triangulation),
        validator_(triangulator_, options.cross_validation) {}

  FrameJoints Run(const FrameDetections& frame) {
    const int num_views = triangulator_.num_views();
    D3P_REQUIRE(static_cast<int>(frame.views.size()) == num_views)
        << "frame " << frame.frame << ": detections for " << frame.views.size() << " views, "
        << num_views << " cameras";
    FrameJoints out;
    out.frame = frame.frame;
    out.person = ChoosePeople(frame);
    out.swapped.assign(num_views, 0);
    std::vector<std::optional<Keypoints18>> keypoints(num_views);
    for (int v = 0; v < num_views; ++v) {
      if (out.person[v] >= 0) keypoints[v] = frame.views[v][out.person[v]];
    }
    EstimateJoints(frame.frame, keypoints, &out);
    // A second round, as a repaired view can bring back joints that show another group's swap.
    for (int round = 0; round < 2 && options_.repair.fix_swaps; ++round) {
      bool any = false;
      for (int v = 0; v < num_views; ++v) {
        if (!keypoints[v]) continue;
        const unsigned char groups = SwapsToRepair(v, *keypoints[v], out);
        if (!groups) continue;
        keypoints[v] = SwapLeftRight(*keypoints[v], groups);
        out.swapped[v] ^= groups;
        any = true;
      }
      if (!any) break;
      EstimateJoints(frame.frame, keypoints, &out);
    }
    // Joints that no three views agree on: the track pass decides them.
    std::vector<PendingJoint>& pending = pending_.emplace_back();
    for (int k = 0; k < kNumKeypoints; ++k) {
      const JointStatus status = out.joints[k].status;
      if (status == JointStatus::kAllViews || status == JointStatus::kSubset ||
          std::popcount(out.joints[k].views_detected) < 2)
        continue;
      pending.push_back({k, RaysOf(keypoints, k)});
    }
    // The subject as followed into the next frame.
    int valid = 0;
    for (int k = 0; k < kNumKeypoints; ++k) {
      if (!out.joints[k].valid()) continue;
      last_[k] = {frame.frame, out.joints[k].point};
      ++valid;
    }
    const int views = static_cast<int>(
        std::count_if(out.person.begin(), out.person.end(), [](int p) { return p >= 0; }));
    if (views >= 2 && valid >= 3) last_found_ = frame.frame;
    return out;
  }

 private:
  std::vector<int> ChoosePeople(const FrameDetections& frame) {
    // Within max_lost_frames frames (by frame id, not by frames read) of where the subject was
    // last found, follow it from its joints of no longer ago than that.
    const int64_t follow_frames = static_cast<int64_t>(options_.person.max_lost_frames) + 1;
    if (last_found_ && frame.frame - *last_found_ <= follow_frames) {
      std::array<std::optional<Eigen::Vector3d>, kNumKeypoints> subject;
      for (int k = 0; k < kNumKeypoints; ++k) {
        if (last_[k] && frame.frame - last_[k]->first <= follow_frames)
          subject[k] = last_[k]->second;
      }
      std::vector<int> followed = FollowSubject(triangulator_, frame, subject, options_);
      if (std::count_if(followed.begin(), followed.end(), [](int p) { return p >= 0; }) >= 2)
        return followed;
    }
    const std::vector<PersonHypothesis> people = FindPeople(triangulator_, frame, options_);
    const int s = ChooseSubject(people, options_.person);
    if (s < 0) return std::vector<int>(triangulator_.num_views(), -1);
    return people[s].person;
  }

  // Joint k's rays from the detections the gate lets through.
  void RaysOf(const std::vector<std::optional<Keypoints18>>& keypoints, int k,
              std::vector<ViewRay>* rays) const {
    rays->clear();
    for (int v = 0; v < triangulator_.num_views(); ++v) {
      if (!keypoints[v]) continue;
      const Keypoint2D& d = (*keypoints[v])[k];
      if (!options_.Uses(d)) continue;
      rays->push_back(
          triangulator_.Ray(v, {d.x, d.y}, options_.detection_sigma_px / std::sqrt(d.confidence)));
    }
  }
  std::vector<ViewRay> RaysOf(const std::vector<std::optional<Keypoints18>>& keypoints,
                              int k) const {
    std::vector<ViewRay> rays;
    RaysOf(keypoints, k, &rays);
    return rays;
  }

  void EstimateJoints(int64_t frame, const std::vector<std::optional<Keypoints18>>& keypoints,
                      FrameJoints* out) {
    for (int k = 0; k < kNumKeypoints; ++k) {
      RaysOf(keypoints, k, &rays_);
      validator_.Estimate(rays_, Recent(k, frame), &out->joints[k]);
    }
  }

 public:
  // After every frame has run, per joint: the frames where only pairs of
  // views agree take the pair on the longest track of candidates through the
  // take (ChooseAlongTracks), the frames where three views agree taking part
  // with their point. On a track with another frame that no longer track
  // beats elsewhere: previous_frame; alone and with no other frame near:
  // two_views where it is the only pair; otherwise missing (the take speaks
  // against it).
  void TrackPass(std::vector<FrameJoints>* frames) {
    D3P_CHECK(frames->size() == pending_.size()) << "track pass over other frames";
    const PointTrackOptions tracking{options_.cross_validation.max_previous_distance_m,
                                     options_.max_previous_age_frames};
    std::vector<FrameCandidates> candidates(frames->size());
    std::vector<const PendingJoint*> pending(frames->size());
    std::vector<AgreeingPair> pairs;
    for (int k = 0; k < kNumKeypoints; ++k) {
      bool any = false;
      for (size_t i = 0; i < frames->size(); ++i) {
        const JointEstimate& j = (*frames)[i].joints[size_t(k)];
        FrameCandidates& c = candidates[i];
        c.frame = (*frames)[i].frame;
        c.candidates.clear();
        pending[i] = nullptr;
        for (const PendingJoint& p : pending_[i]) {
          if (p.joint == k) pending[i] = &p;
        }
        if (pending[i]) {
          any = true;
          validator_.AgreeingPairs(pending[i]->rays, &pairs);
          std::sort(pairs.begin(), pairs.end(), [](const AgreeingPair& a, const AgreeingPair& b) {
            return a.error_px < b.error_px;
          });
          for (const AgreeingPair& pair : pairs) c.candidates.push_back({pair.point, pair.views});
        } else if (j.valid()) {
          c.candidates.push_back({j.point, j.views_used, true});
        }
      }
      if (!any) continue;
      const std::vector<TrackChoice> choices = ChooseAlongTracks(candidates, tracking);
      for (size_t i = 0; i < frames->size(); ++i) {
        if (!pending[i]) continue;
        JointEstimate& j = (*frames)[i].joints[size_t(k)];
        const TrackChoice& choice = choices[i];
        if (choice.track_length >= 2 && !choice.beaten) {
          validator_.EstimateFromViews(pending[i]->rays,
                                       candidates[i].candidates[size_t(choice.index)].views,
                                       JointStatus::kPreviousFrame, &j);
        } else if (choice.isolated) {
          validator_.Estimate(pending[i]->rays, std::nullopt, &j);  // a lone pair, or nothing
        } else {
          validator_.EstimateFromViews(pending[i]->rays, 0, JointStatus::kMissing, &j);
        }
      }
    }
  }

 private:
  // The swap groups of view v whose swapped keypoints fit the other views'
  // joints much better. Each joint is compared with this frame's estimate,
  // else the last one (a swapped view can leave a joint without three views).
  unsigned char SwapsToRepair(int v, const Keypoints18& keypoints,
                              const FrameJoints& joints) const {
    // Medians, so that an outlier among the group's keypoints does not decide.
    unsigned char repair = 0;
    thread_local std::vector<double> original, swapped;
    for (unsigned char group : {kSwapArms, kSwapLegs, kSwapFace}) {
      original.clear();
      swapped.clear();
      for (int k : GroupKeypoints(group)) {
        const JointEstimate& j = joints.joints[k];
        const std::optional<Eigen::Vector3d> reference =
            j.valid() ? std::optional(j.point) : Recent(k, joints.frame);
        if (!reference || triangulator_.Depth(v, *reference) <= 0) continue;
        const Eigen::Vector2d x = triangulator_.Project(v, *reference);
        const Keypoint2D& d = keypoints[k];
        const Keypoint2D& s = keypoints[SwappedKeypoint(k, group)];
        if (options_.Uses(d)) original.push_back((x - Eigen::Vector2d(d.x, d.y)).norm());
        if (options_.Uses(s)) swapped.push_back((x - Eigen::Vector2d(s.x, s.y)).norm());
      }
      if (original.size() < 2 || swapped.size() < 2) continue;
      const double o = Median(original), s = Median(swapped);
      if (s < options_.repair.swap_ratio * o && s <= options_.cross_validation.threshold_px)
        repair |= group;
    }
    return repair;
  }

  // Joint k's last point, if from at most max_previous_age_frames before `frame`.
  std::optional<Eigen::Vector3d> Recent(int k, int64_t frame) const {
    if (last_[k] && frame - last_[k]->first <= options_.max_previous_age_frames)
      return last_[k]->second;
    return std::nullopt;
  }

  const Joints3dOptions& options_;
  Triangulator triangulator_;
  CrossValidator validator_;
  // Each joint's last valid point and its frame (the subject as followed).
  std::array<std::optional<std::pair<int64_t, Eigen::Vector3d>>, kNumKeypoints> last_;
  std::optional<int64_t> last_found_;  // frame where the subject was last found (2+ views)
  std::vector<ViewRay> rays_;
  // Per frame run, its joints left for the track pass with their rays.
  struct PendingJoint {
    int joint;
    std::vector<ViewRay> rays;
  };
  std::vector<std::vector<PendingJoint>> pending_;
};

// Fills runs of missing frames up to max_gap_frames long between two valid frames.
void InterpolateGaps(int max_gap_frames, std::vector<FrameJoints>* frames) {
  for (int k = 0; k < kNumKeypoints; ++k) {
    std::optional<size_t> before;
    for (size_t i = 0; i < frames->size(); ++i) {
      const JointEstimate& j = (*frames)[i].joints[k];
      if (!j.valid()) continue;
      if (before && i > *before + 1) {
        const FrameJoints& a = (*frames)[*before];
        const FrameJoints& b = (*frames)[i];
        if (b.frame - a.frame - 1 <= max_gap_frames) {
          const JointEstimate& ja = a.joints[k];
          const JointEstimate& jb = b.joints[k];
          const Eigen::Matrix3d& larger =
              ja.covariance.trace() > jb.covariance.trace() ? ja.covariance : jb.covariance;
          for (size_t m = *before + 1; m < i; ++m) {
            JointEstimate& g = (*frames)[m].joints[k];
            const double t = static_cast<double>((*frames)[m].frame - a.frame) /
                             static_cast<double>(b.frame - a.frame);
            g.status = JointStatus::kInterpolated;
            g.point = (1 - t) * ja.point + t * jb.point;
            g.covariance = larger;
            g.views_used = 0;
          }
        }
      }
      before = i;
    }
  }
}

}  // namespace

std::vector<FrameJoints> TriangulateSequence(const std::vector<Camera>& cameras,
                                             const std::vector<FrameDetections>& frames,
                                             const Joints3dOptions& options,
                                             const ProgressCallback& progress) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "triangulation options: " << why;
  D3P_REQUIRE(cameras.size() >= 2) << cameras.size() << " cameras; triangulation needs at least 2";
  for (size_t i = 1; i < frames.size(); ++i) {
    D3P_REQUIRE(frames[i].frame > frames[i - 1].frame)
        << "frames out of order: " << frames[i - 1].frame << " then " << frames[i].frame;
  }
  SequenceTriangulator sequence(cameras, options);
  ProgressReporter reporter(progress, "triangulate", static_cast<int64_t>(frames.size()));
  std::vector<FrameJoints> out;
  out.reserve(frames.size());
  for (const FrameDetections& f : frames) {
    out.push_back(sequence.Run(f));
    reporter.Advance();
  }
  if (options.track_pairs) sequence.TrackPass(&out);
  InterpolateGaps(options.repair.max_gap_frames, &out);
  reporter.Finish();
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
