// Several people at once: two synthetic people walking the studio's court in
// opposite directions cross twice, hiding each other in some views; one of
// them is hidden from every camera for a while. Each must come out as one
// person with one id, never the other's joints.

#include "groundtruth/people.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.h"
#include "simulation/studio.h"

namespace d3p {
namespace {

using simulation::Skeleton18;

constexpr unsigned char kAllGroups = kSwapArms | kSwapLegs | kSwapFace;

// The figure mirrored in x (left and right relabelled): it walks its ellipse
// the other way round.
std::vector<Skeleton18> Mirrored(const std::vector<Skeleton18>& figure) {
  std::vector<Skeleton18> out = figure;
  for (size_t f = 0; f < figure.size(); ++f) {
    for (int k = 0; k < kNumKeypoints; ++k) {
      out[f][k] = figure[f][SwappedKeypoint(k, kAllGroups)];
      out[f][k].x() *= -1;
    }
  }
  return out;
}

// Which of `people` a detection shows in `view` (−1: none within 30 px).
int Label(const Camera& camera, const Keypoints18& d,
          const std::vector<const Skeleton18*>& people) {
  int best = -1;
  double nearest = 30;
  for (size_t p = 0; p < people.size(); ++p) {
    std::vector<double> distances;
    for (int k = 0; k < kNumKeypoints; ++k) {
      if (d[k].confidence <= 0) continue;
      distances.push_back(
          (ProjectWorldPoint(camera, (*people[p])[k]) - Eigen::Vector2d(d[k].x, d[k].y)).norm());
    }
    if (distances.empty()) continue;
    std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
    if (distances[distances.size() / 2] < nearest) {
      nearest = distances[distances.size() / 2];
      best = static_cast<int>(p);
    }
  }
  return best;
}

Eigen::AlignedBox2d Box(const Keypoints18& d) {
  Eigen::AlignedBox2d box;
  for (const Keypoint2D& k : d) {
    if (k.confidence > 0) box.extend(Eigen::Vector2d(k.x, k.y));
  }
  return box;
}

TEST(People, TwoPeopleCrossingKeepTheirIds) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const int frames = 250;
  const std::vector<Skeleton18> a = simulation::WalkingFigure(frames, 50, 0, 2.5),
                                b = Mirrored(simulation::WalkingFigure(frames, 50, 0, 1.9));
  double closest = 1e9;
  for (int f = 0; f < frames; ++f)
    closest = std::min(closest, (a[f][1] - b[f][1]).head<2>().norm());
  ASSERT_LT(closest, 0.4) << "the paths must cross";
  simulation::DetectionNoiseOptions noise;  // σ 2 px, 10% outliers, 5% missed
  noise.spurious_rate = 0.2;
  std::vector<FrameDetections> detections = simulation::SimulateDetections(cameras, {a, b}, noise);
  // Occlusion: where the two overlap in a view, the nearer hides the other;
  // person b is behind a pillar for every camera in frames 100-119, between the two crossings
  // (longer than it is followed: it is found again by where it was).
  const int hidden_from = 100, hidden_to = 119;
  int occluded = 0;
  for (int f = 0; f < frames; ++f) {
    const std::vector<const Skeleton18*> truth = {&a[f], &b[f]};
    for (size_t v = 0; v < cameras.size(); ++v) {
      std::vector<Keypoints18>& view = detections[f].views[v];
      std::array<int, 2> at = {-1, -1};
      for (size_t q = 0; q < view.size(); ++q) {
        const int p = Label(cameras[v], view[q], truth);
        if (p >= 0) at[size_t(p)] = static_cast<int>(q);
      }
      int remove = -1;
      if (at[1] >= 0 && f >= hidden_from && f <= hidden_to) remove = at[1];
      if (remove < 0 && at[0] >= 0 && at[1] >= 0) {
        const Eigen::AlignedBox2d ba = Box(view[at[0]]), bb = Box(view[at[1]]);
        const double overlap = ba.intersection(bb).volume();
        if (overlap > 0.5 * std::min(ba.volume(), bb.volume())) {
          const Triangulator depth({cameras[v]});
          remove = depth.Depth(0, a[f][1]) > depth.Depth(0, b[f][1]) ? at[0] : at[1];
          ++occluded;
        }
      }
      if (remove >= 0) view.erase(view.begin() + remove);
    }
  }
  EXPECT_GT(occluded, 20) << "view-frames where one person hides the other";

  const Joints3dOptions options;
  int left_out = 0;
  const std::vector<PersonJoints> people =
      TriangulatePeople(cameras, detections, options, {}, {}, &left_out);
  ASSERT_EQ(people.size(), 2u) << left_out << " left out";
  // Each output person against both truths, frame by frame.
  std::array<int, 2> covered{};
  for (const PersonJoints& person : people) {
    std::array<int, 2> matches{};
    std::array<bool, 2> before_and_after{};
    double error = 0;
    int points = 0;
    for (const FrameJoints& f : person.frames) {
      std::array<double, 2> distance{};
      int valid = 0;
      for (int k = 0; k < kNumKeypoints; ++k) {
        const JointEstimate& j = f.joints[k];
        if (!j.valid()) continue;
        ++valid;
        distance[0] += (j.point - a[f.frame][k]).norm();
        distance[1] += (j.point - b[f.frame][k]).norm();
      }
      if (valid == 0) continue;
      const int who = distance[0] < distance[1] ? 0 : 1;
      ++matches[who];
      error += 1000 * distance[who];
      points += valid;
      if (f.frame < hidden_from) before_and_after[0] = true;
      if (f.frame > hidden_to) before_and_after[1] = true;
    }
    const int who = matches[0] > matches[1] ? 0 : 1;
    std::printf(
        "person %d: %zu frames (%lld-%lld), %d as %c, %d as the other; mean error %.1f mm\n",
        person.id, person.frames.size(), static_cast<long long>(person.frames.front().frame),
        static_cast<long long>(person.frames.back().frame), matches[who], "ab"[who],
        matches[1 - who], error / std::max(1, points));
    EXPECT_EQ(matches[1 - who], 0) << "person " << person.id << " took the other's joints";
    EXPECT_LE(error / std::max(1, points), 15.0) << "person " << person.id;
    EXPECT_TRUE(before_and_after[0] && before_and_after[1])
        << "person " << person.id << " spans the frames where b is hidden";
    covered[size_t(who)] += matches[who];
  }
  EXPECT_GE(covered[0], 0.98 * frames);
  EXPECT_GE(covered[1], 0.98 * (frames - (hidden_to - hidden_from + 1)));
}

TEST(People, BadOptionsAreErrors) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  PeopleOptions bad;
  bad.min_frames = 0;
  std::string why;
  EXPECT_FALSE(bad.Check(&why));
  EXPECT_NE(why.find("min_frames"), std::string::npos);
  EXPECT_THROW(TriangulatePeople(cameras, {}, {}, bad), Error);
  EXPECT_TRUE(TriangulatePeople(cameras, {}, {}).empty());
}

}  // namespace
}  // namespace d3p
