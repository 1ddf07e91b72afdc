#include "groundtruth/point_tracks.h"

#include <algorithm>
#include <bit>
#include <tuple>

#include "core/error.h"

namespace d3p {

bool PointTrackOptions::Check(std::string* why) const {
  if (!(max_step_m > 0)) {
    if (why) *why = "max_step_m must be positive, got " + FormatDouble(max_step_m);
    return false;
  }
  if (max_age_frames < 1) {
    if (why) *why = "max_age_frames must be at least 1, got " + std::to_string(max_age_frames);
    return false;
  }
  return true;
}

namespace {

// How well a candidate's views continue a track's: 0 the same views (one
// set within the other), 1 a view in common, 2 none.
int Kinship(std::uint32_t candidate, std::uint32_t track) {
  if ((candidate & track) == candidate || (candidate & track) == track) return 0;
  return (candidate & track) ? 1 : 2;
}

}  // namespace

std::vector<TrackChoice> ChooseAlongTracks(std::span<const FrameCandidates> frames,
                                           const PointTrackOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "point tracks: " << why;
  struct Track {
    std::uint32_t views;
    Eigen::Vector3d last;
    int64_t last_frame;
    int length;
  };
  std::vector<Track> tracks;
  // Per frame and candidate, the tracks it continued or began.
  std::vector<std::vector<std::vector<int>>> joined(frames.size());
  std::vector<std::tuple<double, int, int, int>> links;  // distance, kinship, candidate, track
  std::vector<bool> track_taken;
  for (size_t f = 0; f < frames.size(); ++f) {
    const FrameCandidates& frame = frames[f];
    D3P_REQUIRE(f == 0 || frame.frame > frames[f - 1].frame)
        << "point tracks: frames out of order: " << frames[f - 1].frame << " then " << frame.frame;
    const int n = static_cast<int>(frame.candidates.size());
    links.clear();
    for (int t = 0; t < static_cast<int>(tracks.size()); ++t) {
      const int64_t since = frame.frame - tracks[t].last_frame;
      if (since > options.max_age_frames) continue;
      for (int c = 0; c < n; ++c) {
        const double d = (frame.candidates[c].point - tracks[t].last).norm();
        if (d <= options.max_step_m * static_cast<double>(since))
          links.emplace_back(d, Kinship(frame.candidates[c].views, tracks[t].views), c, t);
      }
    }
    std::sort(links.begin(), links.end());
    joined[f].assign(n, {});
    track_taken.assign(tracks.size(), false);
    for (const auto& [d, kinship, c, t] : links) {
      const PointCandidate& candidate = frame.candidates[c];
      if (track_taken[t]) continue;
      // An anchor continues every track of its views' subsets; a pair one track.
      const bool more = candidate.anchor && kinship == 0 &&
                        (tracks[t].views & candidate.views) == tracks[t].views;
      if (!joined[f][c].empty() && !more) continue;
      joined[f][c].push_back(t);
      track_taken[t] = true;
    }
    for (int c = 0; c < n; ++c) {
      if (joined[f][c].empty()) {
        joined[f][c].push_back(static_cast<int>(tracks.size()));
        tracks.push_back({frame.candidates[c].views, frame.candidates[c].point, frame.frame, 0});
      }
      for (int t : joined[f][c]) {
        if (!frame.candidates[c].anchor) tracks[t].views = frame.candidates[c].views;
        tracks[t].last = frame.candidates[c].point;
        tracks[t].last_frame = frame.frame;
        ++tracks[t].length;
      }
    }
  }
  std::vector<TrackChoice> out(frames.size());
  std::vector<bool> lost(tracks.size(), false);
  for (size_t f = 0; f < frames.size(); ++f) {
    for (int c = 0; c < static_cast<int>(joined[f].size()); ++c) {
      int length = 0;
      for (int t : joined[f][c]) length = std::max(length, tracks[t].length);
      if (length > out[f].track_length) out[f] = {c, length};
    }
    for (int c = 0; c < static_cast<int>(joined[f].size()); ++c) {
      if (c == out[f].index) continue;
      for (int t : joined[f][c]) lost[t] = true;
    }
  }
  for (size_t f = 0; f < frames.size(); ++f) {
    if (out[f].index >= 0) {
      for (int t : joined[f][size_t(out[f].index)]) out[f].beaten = out[f].beaten || lost[t];
    }
    bool neighbours = false;
    for (size_t g = f; g-- > 0 && frames[f].frame - frames[g].frame <= options.max_age_frames;)
      neighbours |= !frames[g].candidates.empty();
    for (size_t g = f + 1;
         g < frames.size() && frames[g].frame - frames[f].frame <= options.max_age_frames; ++g)
      neighbours |= !frames[g].candidates.empty();
    out[f].isolated = !neighbours;
  }
  return out;
}

}  // namespace d3p
