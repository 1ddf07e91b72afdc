#pragma once

// Choosing one of several candidate 3D points per frame by following them
// through time. Each candidate comes from a set of views (a pair whose rays
// meet, or three or more that agree: an anchor). Candidates are joined into
// tracks frame by frame: nearest first, within a step per frame, one candidate per
// track and frame; between tracks equally near (as after an anchor that
// continued both), the one of the same views (one set within the other),
// then one sharing a view. An anchor continues every track of its views'
// subsets, which keep their own views (a pair gives the track its views, so
// that a track follows a subject who turns). A track lives on for a few
// frames without a point. Each frame then takes its candidate on the
// longest track, unless that track loses to a longer one in another frame:
// a wrong point that two views agree on for a few frames loses against the
// joint seen through the take, also where that joint is not seen.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace d3p {

struct PointTrackOptions {
  // A point joins a track whose last point lies within this per frame (by
  // id) since: 0.1 m is 5 m/s at 50 fps.
  double max_step_m = 0.1;
  int max_age_frames = 2;  // a track takes points up to this many frames (by id) after its last

  bool Check(std::string* why) const;
};

struct PointCandidate {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::uint32_t views = 0;  // bit v: view v made it
  bool anchor = false;      // three or more views agree: it continues several tracks
};

// One frame's candidates, best first (a tie in track length goes to the earlier one).
struct FrameCandidates {
  int64_t frame = 0;
  std::vector<PointCandidate> candidates;
};

struct TrackChoice {
  int index = -1;        // the candidate taken; −1 where the frame has none
  int track_length = 0;  // candidates on its track, this one included
  // No other frame within max_age_frames (before or after) has a candidate:
  // nothing speaks for or against this frame's.
  bool isolated = false;
  // Its track is not taken in another frame, where a longer track's
  // candidate is: the take speaks for another point.
  bool beaten = false;
};

// Frames in time order (strictly increasing ids); one choice per frame.
std::vector<TrackChoice> ChooseAlongTracks(std::span<const FrameCandidates> frames,
                                           const PointTrackOptions& options);

}  // namespace d3p
