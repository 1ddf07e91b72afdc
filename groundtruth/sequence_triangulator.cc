// The joints of one subject through a sequence (SequenceTriangulator: the
// subject chosen and followed, each frame cross-validated, swaps repaired,
// the frames only pairs see decided by tracks, gaps filled), and of every
// person with a stable id (TriangulatePeople).

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <optional>
#include <tuple>

#include "core/error.h"
#include "groundtruth/joints3d.h"
#include "groundtruth/people.h"
#include "groundtruth/person_association.h"
#include "groundtruth/point_tracks.h"

namespace d3p {
namespace {

// The frame must hold one list of detections per camera.
void CheckFrameViews(const FrameDetections& frame, int num_views) {
  D3P_REQUIRE(static_cast<int>(frame.views.size()) == num_views)
      << "frame " << frame.frame << ": detections for " << frame.views.size() << " views, "
      << num_views << " cameras";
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

class SequenceTriangulator {
 public:
  SequenceTriangulator(const std::vector<Camera>& cameras, const Joints3dOptions& options)
      : options_(options),
        triangulator_(cameras, options.triangulation),
        validator_(triangulator_, options.cross_validation) {}

  // The subject by the person options: followed, else chosen anew.
  FrameJoints Run(const FrameDetections& frame) {
    CheckFrameViews(frame, triangulator_.num_views());
    return RunWith(frame, ChoosePeople(frame));
  }

  // With the detections `person` names (per view, −1 for none).
  FrameJoints RunWith(const FrameDetections& frame, std::vector<int> person) {
    CheckFrameViews(frame, triangulator_.num_views());
    const int num_views = triangulator_.num_views();
    FrameJoints out;
    out.frame = frame.frame;
    out.person = std::move(person);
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
    if (views >= 2 && valid >= 3) {
      last_found_ = frame.frame;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (const JointEstimate& j : out.joints) {
        if (j.valid()) sum += j.point;
      }
      centre_ = sum / valid;
    }
    return out;
  }

  // The subject's joints to follow into `frame`: those of at most
  // person.max_lost_frames + 1 frames before it, while it was found as
  // recently; none otherwise.
  SubjectJoints Followed(int64_t frame) const {
    const int64_t follow_frames = static_cast<int64_t>(options_.person.max_lost_frames) + 1;
    std::array<std::optional<Eigen::Vector3d>, kNumKeypoints> subject;
    if (!last_found_ || frame - *last_found_ > follow_frames) return subject;
    for (int k = 0; k < kNumKeypoints; ++k) {
      if (last_[k] && frame - last_[k]->first <= follow_frames) subject[k] = last_[k]->second;
    }
    return subject;
  }
  // The frame where the subject was last found (two views or more, three
  // joints), and the mean of its joints there.
  const std::optional<int64_t>& last_found() const { return last_found_; }
  const Eigen::Vector3d& centre() const { return centre_; }

 private:
  std::vector<int> ChoosePeople(const FrameDetections& frame) {
    // Within max_lost_frames frames (by frame id, not by frames read) of where the subject was
    // last found, follow it from its joints of no longer ago than that.
    const SubjectJoints subject = Followed(frame.frame);
    if (std::any_of(subject.begin(), subject.end(), [](const auto& j) { return j.has_value(); })) {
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
    const PointTrackOptions tracking{options_.track_step_m, options_.max_previous_age_frames};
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
      for (int k : SwapGroupKeypoints(group)) {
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
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();  // the mean of its joints there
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

void CheckSequence(const std::vector<Camera>& cameras, const std::vector<FrameDetections>& frames,
                   const Joints3dOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "triangulation options: " << why;
  D3P_REQUIRE(cameras.size() >= 2) << cameras.size() << " cameras; triangulation needs at least 2";
  for (size_t i = 1; i < frames.size(); ++i) {
    D3P_REQUIRE(frames[i].frame > frames[i - 1].frame)
        << "frames out of order: " << frames[i - 1].frame << " then " << frames[i].frame;
  }
}

}  // namespace

std::vector<FrameJoints> TriangulateSequence(const std::vector<Camera>& cameras,
                                             const std::vector<FrameDetections>& frames,
                                             const Joints3dOptions& options,
                                             const ProgressCallback& progress) {
  CheckSequence(cameras, frames, options);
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

bool PeopleOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (reidentify_frames < 0)
    return fail("people.reidentify_frames must be non-negative, got " +
                std::to_string(reidentify_frames));
  if (!(reidentify_m >= 0))
    return fail("people.reidentify_m must be non-negative, got " + FormatDouble(reidentify_m));
  if (min_frames < 1)
    return fail("people.min_frames must be at least 1, got " + std::to_string(min_frames));
  if (min_views_to_begin < 2)
    return fail("people.min_views_to_begin must be at least 2, got " +
                std::to_string(min_views_to_begin));
  return true;
}

namespace {

// A person being followed; ids are given to the people kept, at the end.
struct TrackedPerson {
  TrackedPerson(const std::vector<Camera>& cameras, const Joints3dOptions& options)
      : sequence(cameras, options) {}
  SequenceTriangulator sequence;
  std::vector<FrameJoints> frames;
};

// Per person, the detections that follow it into `frame`: every (person,
// view, detection) within the gate, nearest first, one person per detection
// and view; a person with fewer than two views keeps none.
std::vector<std::vector<int>> FollowPeople(
    const Triangulator& triangulator, const FrameDetections& frame,
    const std::vector<std::unique_ptr<TrackedPerson>>& people, const Joints3dOptions& options) {
  const int num_views = triangulator.num_views();
  std::vector<std::tuple<double, size_t, int, int>> links;  // distance, person, view, detection
  for (size_t p = 0; p < people.size(); ++p) {
    const SubjectJoints subject = people[p]->sequence.Followed(frame.frame);
    if (std::none_of(subject.begin(), subject.end(), [](const auto& j) { return j.has_value(); }))
      continue;
    for (int v = 0; v < num_views; ++v) {
      const ProjectedJoints projected = ProjectJoints(triangulator, v, subject);
      for (size_t q = 0; q < frame.views[v].size(); ++q) {
        const double d = FollowDistance(frame.views[v][q], projected, options);
        if (d < options.person.gate_px) links.emplace_back(d, p, v, static_cast<int>(q));
      }
    }
  }
  std::sort(links.begin(), links.end());
  std::vector<std::vector<int>> assigned(people.size(), std::vector<int>(num_views, -1));
  std::vector<std::vector<bool>> taken(num_views);
  for (int v = 0; v < num_views; ++v) taken[v].assign(frame.views[v].size(), false);
  for (const auto& [d, p, v, q] : links) {
    if (assigned[p][v] >= 0 || taken[v][q]) continue;
    assigned[p][v] = q;
    taken[v][q] = true;
  }
  for (std::vector<int>& a : assigned) {
    if (std::count_if(a.begin(), a.end(), [](int q) { return q >= 0; }) < 2)
      std::fill(a.begin(), a.end(), -1);
  }
  return assigned;
}

}  // namespace

std::vector<PersonJoints> TriangulatePeople(const std::vector<Camera>& cameras,
                                            const std::vector<FrameDetections>& frames,
                                            const Joints3dOptions& options,
                                            const PeopleOptions& people_options,
                                            const ProgressCallback& progress, int* left_out) {
  CheckSequence(cameras, frames, options);
  std::string why;
  D3P_REQUIRE(people_options.Check(&why)) << "triangulation options: " << why;
  const Triangulator triangulator(cameras, options.triangulation);
  const int num_views = triangulator.num_views();
  std::vector<std::unique_ptr<TrackedPerson>> people;  // every person begun, in order
  ProgressReporter reporter(progress, "triangulate", static_cast<int64_t>(frames.size()));
  for (const FrameDetections& frame : frames) {
    CheckFrameViews(frame, num_views);
    // People still expected: found no longer ago than reidentify_frames.
    auto live = [&](const TrackedPerson& p) {
      const auto& last = p.sequence.last_found();
      return last && frame.frame - *last <= people_options.reidentify_frames;
    };
    std::vector<std::vector<int>> assigned = FollowPeople(triangulator, frame, people, options);
    // The detections no one followed, as a frame of their own.
    FrameDetections rest{frame.frame, std::vector<std::vector<Keypoints18>>(num_views)};
    std::vector<std::vector<int>> index(num_views);
    for (int v = 0; v < num_views; ++v) {
      for (size_t q = 0; q < frame.views[v].size(); ++q) {
        bool taken = false;
        for (const std::vector<int>& a : assigned) taken |= a[v] == static_cast<int>(q);
        if (taken) continue;
        rest.views[v].push_back(frame.views[v][q]);
        index[v].push_back(static_cast<int>(q));
      }
    }
    const int min_views = std::min(people_options.min_views_to_begin, num_views);
    for (const PersonHypothesis& h : FindPeople(triangulator, rest, options)) {
      if (h.views < min_views) continue;
      std::vector<int> person(num_views, -1);
      for (int v = 0; v < num_views; ++v) {
        if (h.person[v] >= 0) person[v] = index[v][size_t(h.person[v])];
      }
      // Someone lost not long ago, near where it was last: the same person.
      int found = -1;
      double nearest = people_options.reidentify_m;
      for (size_t p = 0; p < people.size(); ++p) {
        const bool idle =
            std::all_of(assigned[p].begin(), assigned[p].end(), [](int q) { return q < 0; });
        if (!idle || !live(*people[p])) continue;
        const double d = (people[p]->sequence.centre() - h.centre).head<2>().norm();
        if (d <= nearest) {
          nearest = d;
          found = static_cast<int>(p);
        }
      }
      if (found < 0) {
        people.push_back(std::make_unique<TrackedPerson>(cameras, options));
        assigned.emplace_back(num_views, -1);
        found = static_cast<int>(people.size()) - 1;
      }
      assigned[size_t(found)] = person;
    }
    for (size_t p = 0; p < people.size(); ++p) {
      TrackedPerson& person = *people[p];
      const bool seen =
          std::any_of(assigned[p].begin(), assigned[p].end(), [](int q) { return q >= 0; });
      if (!seen && !live(person)) continue;
      person.frames.push_back(person.sequence.RunWith(frame, assigned[p]));
    }
    reporter.Advance();
  }
  std::vector<PersonJoints> out;
  int dropped = 0;
  for (const std::unique_ptr<TrackedPerson>& person : people) {
    std::vector<FrameJoints>& f = person->frames;
    if (options.track_pairs) person->sequence.TrackPass(&f);
    InterpolateGaps(options.repair.max_gap_frames, &f);
    auto any_joint = [](const FrameJoints& j) {
      return std::any_of(j.joints.begin(), j.joints.end(),
                         [](const JointEstimate& e) { return e.valid(); });
    };
    const auto first = std::find_if(f.begin(), f.end(), any_joint);
    const auto last = std::find_if(f.rbegin(), f.rend(), any_joint).base();
    const int full = static_cast<int>(std::count_if(f.begin(), f.end(), [&](const FrameJoints& j) {
      return std::count_if(j.joints.begin(), j.joints.end(), [](const JointEstimate& e) {
               return e.valid();
             }) >= options.person.min_joints;
    }));
    if (first >= last || full < people_options.min_frames) {
      ++dropped;
      continue;
    }
    out.push_back({static_cast<int>(out.size()) + 1, std::vector<FrameJoints>(first, last)});
  }
  if (left_out) *left_out = dropped;
  reporter.Finish();
  return out;
}

}  // namespace d3p
