// Choosing among candidate points by the tracks they form, on hand-made
// sequences whose right choice is known.

#include "groundtruth/point_tracks.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace d3p {
namespace {

Eigen::Vector3d Walk(int frame) { return {0.02 * frame, 1.0, 1.6}; }  // 2 cm per frame

constexpr std::uint32_t kFront = 0b0011, kBack = 0b1100, kMixed = 0b1010;

// The joint that two front views see through the take against a wrong point
// 17 cm away that the two back views agree on in the first 10 frames (listed
// first, as if its error were smaller), in frame 0 with a front view as a
// triple: the anchor begins the wrong track, which loses, also in frame 5,
// where the front views see nothing.
TEST(PointTracks, TheLongerTrackWinsOverAPointThatAgreesForAFewFrames) {
  std::vector<FrameCandidates> frames;
  const Eigen::Vector3d offset(0, -0.17, 0);
  for (int f = 0; f < 40; ++f) {
    FrameCandidates c{f, {}};
    if (f == 0) c.candidates.push_back({Walk(f) + offset, kBack | 1, true});
    if (f > 0 && f < 10) c.candidates.push_back({Walk(f) + offset, kBack});
    if (f > 0 && f != 5) c.candidates.push_back({Walk(f), kFront});
    frames.push_back(c);
  }
  const std::vector<TrackChoice> choices = ChooseAlongTracks(frames, {});
  EXPECT_EQ(choices[0].index, 0);
  EXPECT_EQ(choices[0].track_length, 10);
  EXPECT_TRUE(choices[0].beaten);
  EXPECT_EQ(choices[5].index, 0);
  EXPECT_TRUE(choices[5].beaten);
  for (int f = 1; f < 10; ++f) {
    if (f == 5) continue;
    EXPECT_EQ(choices[f].index, 1) << f;
    EXPECT_EQ(choices[f].track_length, 38) << f;
    EXPECT_FALSE(choices[f].beaten) << f;
  }
  for (int f = 10; f < 40; ++f) EXPECT_EQ(choices[f].index, 0) << f;
  for (const TrackChoice& c : choices) EXPECT_FALSE(c.isolated);
}

// A triple of the front views and one back view decides frames 7-9 at a
// point nearer the wrong pair (front view 1 with back view 3) than the
// front pair: the anchor continues both, each keeps its views, and from
// frame 10 on the front pair continues its own track.
TEST(PointTracks, AnAnchorContinuesTheTracksOfItsViewsWhichKeepTheirViews) {
  std::vector<FrameCandidates> frames;
  const Eigen::Vector3d mixed(0, 0.08, 0), anchor(0, 0.05, 0);
  for (int f = 0; f < 30; ++f) {
    FrameCandidates c{f, {}};
    if (f < 7) {
      c.candidates = {{Walk(f) + mixed, kMixed}, {Walk(f), kFront}};
    } else if (f < 10) {
      c.candidates = {{Walk(f) + anchor, kFront | kMixed, true}};
    } else {
      c.candidates = {{Walk(f), kFront}};
    }
    frames.push_back(c);
  }
  const std::vector<TrackChoice> choices = ChooseAlongTracks(frames, {});
  for (int f = 0; f < 7; ++f) {
    EXPECT_EQ(choices[f].index, 1) << f;
    EXPECT_EQ(choices[f].track_length, 30) << f;
  }
}

// A track lives on across max_age_frames − 1 frames without a point (by
// frame id); a longer break starts a new track.
TEST(PointTracks, ATrackBridgesShortBreaksOnly) {
  std::vector<FrameCandidates> frames;
  for (int f : {0, 1, 2, 4, 5, 9, 10, 11}) frames.push_back({f, {{Walk(f), kFront}}});
  const std::vector<TrackChoice> choices = ChooseAlongTracks(frames, {0.1, 2});
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(choices[i].track_length, 5) << i;
  for (size_t i = 5; i < 8; ++i) EXPECT_EQ(choices[i].track_length, 3) << i;
}

// The step grows with the frames since the track's last point: 15 cm is too
// far one frame later (0.1 m per frame), not two frames later.
TEST(PointTracks, TheStepIsPerFrameSinceTheLastPoint) {
  const Eigen::Vector3d jump(0.15, 0, 0);
  std::vector<FrameCandidates> frames = {{0, {{Walk(0), kFront}}}, {1, {{Walk(0) + jump, kFront}}}};
  EXPECT_EQ(ChooseAlongTracks(frames, {}).back().track_length, 1);
  frames[1].frame = 2;
  EXPECT_EQ(ChooseAlongTracks(frames, {}).back().track_length, 2);
}

// One point per track and frame, the nearest first: two tracks 10 cm apart
// keep their points although each point lies within the step of both.
TEST(PointTracks, NearestPairsJoinFirst) {
  std::vector<FrameCandidates> frames;
  const Eigen::Vector3d apart(0.1, 0, 0);
  for (int f = 0; f < 6; ++f) frames.push_back({f, {{Walk(f), kFront}, {Walk(f) + apart, kBack}}});
  frames.push_back({6, {{Walk(6) + apart, kBack}}});
  std::vector<TrackChoice> choices = ChooseAlongTracks(frames, {});
  EXPECT_EQ(choices[6].track_length, 7);
  for (int f = 0; f < 6; ++f) {
    EXPECT_EQ(choices[f].index, 1) << f;  // the longer track: the second point's
    EXPECT_EQ(choices[f].track_length, 7) << f;
  }
  // With the other track's views, the nearest track still takes the point.
  frames.back().candidates[0].views = kFront;
  choices = ChooseAlongTracks(frames, {});
  EXPECT_EQ(choices[6].track_length, 7);
  // A point beyond the step starts its own track.
  frames.push_back({7, {{Walk(7) + apart + Eigen::Vector3d(0, 0, 0.3), kBack}}});
  EXPECT_EQ(ChooseAlongTracks(frames, {}).back().track_length, 1);
}

TEST(PointTracks, IsolatedFramesFramesWithoutCandidatesAndBadInput) {
  std::vector<FrameCandidates> frames = {
      {0, {}}, {1, {{Walk(1), kFront}}}, {5, {{Walk(5), kFront}}}, {6, {}}};
  const std::vector<TrackChoice> choices = ChooseAlongTracks(frames, {});
  EXPECT_EQ(choices[0].index, -1);
  EXPECT_EQ(choices[0].track_length, 0);
  EXPECT_EQ(choices[1].index, 0);
  EXPECT_EQ(choices[1].track_length, 1);
  EXPECT_TRUE(choices[1].isolated);
  EXPECT_TRUE(choices[2].isolated);
  EXPECT_FALSE(choices[3].isolated);
  frames.push_back({6, {}});
  EXPECT_THROW(ChooseAlongTracks(frames, {}), Error);
  EXPECT_THROW(ChooseAlongTracks({}, {0, 2}), Error);
  EXPECT_THROW(ChooseAlongTracks({}, {0.1, 0}), Error);
}

}  // namespace
}  // namespace d3p
