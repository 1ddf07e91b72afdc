// Person association on scenes of known answer: four cameras round the
// court, the 18 keypoints of standing people projected into each view with
// noise, the people's order shuffled per view and one-view spurious
// detections added. The truth is where each generated person's detection
// was put in each view; FindPeople must find every person with exactly those
// detections, ChooseSubject must pick by its rule, and FollowSubject must
// follow the subject's last joints to its detections.

#include "groundtruth/person_association.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/camera.h"
#include "core/rigid3.h"

namespace d3p {
namespace {

using Skeleton = std::array<Eigen::Vector3d, kNumKeypoints>;
using SubjectJoints = std::array<std::optional<Eigen::Vector3d>, kNumKeypoints>;

// Four cameras on a 4 m circle, 1.6 m high, looking at the court's middle,
// with a mild barrel lens; people within about 1.2 m of the middle fill a
// third of the image height.
std::vector<Camera> FourCameras() {
  std::vector<Camera> cameras;
  for (int i = 0; i < 4; ++i) {
    Camera c;
    c.name = "cam" + std::to_string(i);
    c.width = 1920;
    c.height = 1080;
    c.fx = c.fy = 1100;
    c.cx = 959.5;
    c.cy = 539.5;
    c.model = DistortionModel::kOpenCV5;
    c.distortion = {-0.08, 0.02, 0.0005, -0.0003, 0.0};
    const double azimuth = std::numbers::pi / 4 + i * std::numbers::pi / 2;
    const Eigen::Vector3d centre(4 * std::cos(azimuth), 4 * std::sin(azimuth), 1.6);
    c.cam_from_world = CamFromWorldLookingAt(centre, Eigen::Vector3d(0, 0, 1));
    cameras.push_back(c);
  }
  return cameras;
}

// A standing person's 18 keypoints (COCO-18 order) at floor point `xy`,
// facing `yaw` (radians from +x), each jittered by up to 2 cm so no two
// people are alike.
Skeleton StandingPerson(const Eigen::Vector2d& xy, double yaw, std::mt19937* rng) {
  // (forward, left, up) in metres.
  static const double kBody[kNumKeypoints][3] = {
      {0.10, 0, 1.62},     {0, 0, 1.47},        {0, -0.19, 1.44},     {0.02, -0.24, 1.16},
      {0.10, -0.26, 0.90}, {0, 0.19, 1.44},     {0.02, 0.24, 1.16},   {0.10, 0.26, 0.90},
      {0, -0.10, 0.95},    {0.03, -0.11, 0.52}, {-0.02, -0.11, 0.09}, {0, 0.10, 0.95},
      {0.03, 0.11, 0.52},  {-0.02, 0.11, 0.09}, {0.08, -0.035, 1.67}, {0.08, 0.035, 1.67},
      {0.0, -0.075, 1.64}, {0.0, 0.075, 1.64}};
  std::uniform_real_distribution<double> jitter(-0.02, 0.02);
  Skeleton s;
  for (int k = 0; k < kNumKeypoints; ++k) {
    const double f = kBody[k][0] + jitter(*rng), l = kBody[k][1] + jitter(*rng);
    const double up = kBody[k][2] + jitter(*rng);
    s[k] = Eigen::Vector3d(xy.x() + std::cos(yaw) * f - std::sin(yaw) * l,
                           xy.y() + std::sin(yaw) * f + std::cos(yaw) * l, up);
  }
  return s;
}

Skeleton Moved(Skeleton s, const Eigen::Vector3d& by) {
  for (Eigen::Vector3d& p : s) p += by;
  return s;
}

SubjectJoints AllJoints(const Skeleton& s) {
  SubjectJoints joints;
  for (int k = 0; k < kNumKeypoints; ++k) joints[k] = s[k];
  return joints;
}

Eigen::Vector3d Centroid(const Skeleton& s) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : s) sum += p;
  return sum / kNumKeypoints;
}

// The detection of `person` in `camera`: projections with Gaussian noise
// (σ pixels per axis), confidence 0.9. The scene must fit in the image.
Keypoints18 Detect(const Camera& camera, const Skeleton& person, double sigma, std::mt19937* rng) {
  std::normal_distribution<double> noise(0, sigma);
  Keypoints18 d;
  for (int k = 0; k < kNumKeypoints; ++k) {
    EXPECT_TRUE(IsInFront(camera, person[k]));
    const Eigen::Vector2d x = ProjectWorldPoint(camera, person[k]);
    EXPECT_TRUE(x.x() > 0 && x.y() > 0 && x.x() < camera.width - 1 && x.y() < camera.height - 1)
        << "test setup: keypoint " << k << " outside " << camera.name << " at " << x.transpose();
    d[k] = {x.x() + noise(*rng), x.y() + noise(*rng), 0.9};
  }
  return d;
}

// The detection with the left and right of arms, legs and face exchanged, as
// a detector may give it (COCO-18 pairs, written out here).
Keypoints18 SwappedLeftRight(const Keypoints18& d) {
  static const int kPairs[][2] = {{2, 5},  {3, 6},   {4, 7},   {8, 11},
                                  {9, 12}, {10, 13}, {14, 15}, {16, 17}};
  Keypoints18 s = d;
  for (const auto& [a, b] : kPairs) std::swap(s[a], s[b]);
  return s;
}

// A detection of no one: keypoints anywhere in the image.
Keypoints18 Spurious(const Camera& camera, std::mt19937* rng) {
  std::uniform_real_distribution<double> x(0, camera.width - 1), y(0, camera.height - 1);
  Keypoints18 d;
  for (Keypoint2D& k : d) k = {x(*rng), y(*rng), 0.8};
  return d;
}

struct Scene {
  std::vector<Camera> cameras;
  std::vector<Skeleton> people;  // the truth
  FrameDetections frame;
  // where[p][v]: the index of person p's detection in view v (−1: not detected).
  std::vector<std::vector<int>> where;
  std::vector<std::vector<int>> spurious;  // per view, the spurious detections' indices
};

// Detections of every person in every view but those in `missing` (person,
// view), `spurious` one-view detections per view, in a shuffled order.
Scene MakeScene(const std::vector<Skeleton>& people, std::mt19937* rng, int spurious = 1,
                const std::vector<std::pair<int, int>>& missing = {}, double sigma = 1.0) {
  Scene scene;
  scene.cameras = FourCameras();
  scene.people = people;
  const int num_views = static_cast<int>(scene.cameras.size());
  scene.frame.views.resize(num_views);
  scene.where.assign(people.size(), std::vector<int>(num_views, -1));
  scene.spurious.resize(num_views);
  for (int v = 0; v < num_views; ++v) {
    // Who is where: person p, or −1 for a spurious detection.
    std::vector<std::pair<int, Keypoints18>> entries;
    for (size_t p = 0; p < people.size(); ++p) {
      if (std::find(missing.begin(), missing.end(), std::pair<int, int>(static_cast<int>(p), v)) !=
          missing.end())
        continue;
      entries.emplace_back(static_cast<int>(p), Detect(scene.cameras[v], people[p], sigma, rng));
    }
    for (int s = 0; s < spurious; ++s) entries.emplace_back(-1, Spurious(scene.cameras[v], rng));
    std::shuffle(entries.begin(), entries.end(), *rng);
    for (size_t i = 0; i < entries.size(); ++i) {
      const int person = entries[i].first;
      if (person >= 0) {
        scene.where[person][v] = static_cast<int>(i);
      } else {
        scene.spurious[v].push_back(static_cast<int>(i));
      }
      scene.frame.views[v].push_back(entries[i].second);
    }
  }
  return scene;
}

// The generated person whose detections a hypothesis holds in all its
// views (−1: none, or it mixes people).
int WhoIs(const PersonHypothesis& h, const Scene& scene) {
  for (size_t p = 0; p < scene.people.size(); ++p) {
    bool all = true;
    for (size_t v = 0; v < h.person.size(); ++v) all &= h.person[v] == scene.where[p][v];
    if (all) return static_cast<int>(p);
  }
  return -1;
}

// Two people at least 1 m apart within 1.1 m of the middle.
std::vector<Skeleton> TwoPeople(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-0.8, 0.8), yaw(-std::numbers::pi, std::numbers::pi);
  Eigen::Vector2d a, b;
  do {
    a = {u(*rng), u(*rng)};
    b = {u(*rng), u(*rng)};
  } while ((a - b).norm() < 1.0);
  return {StandingPerson(a, yaw(*rng), rng), StandingPerson(b, yaw(*rng), rng)};
}

TEST(FindPeople, FindsEachPersonWithItsDetectionsWhateverTheirOrder) {
  std::mt19937 rng(31);
  const Joints3dOptions options;
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Scene scene = MakeScene(TwoPeople(&rng), &rng, 2);
    const Triangulator triangulator(scene.cameras);
    const std::vector<PersonHypothesis> people = FindPeople(triangulator, scene.frame, options);
    ASSERT_EQ(people.size(), 2u);
    std::vector<bool> found(2, false);
    for (const PersonHypothesis& h : people) {
      const int p = WhoIs(h, scene);
      ASSERT_GE(p, 0) << "a set of detections that is no generated person";
      EXPECT_FALSE(found[p]) << "person " << p << " found twice";
      found[p] = true;
      EXPECT_EQ(h.views, 4);
      // Every keypoint agrees in every view: 18 joints × 4 views.
      EXPECT_EQ(h.agreeing, 4 * kNumKeypoints);
      // The centre is the mean of the person's joints (1 px is about 4 mm here).
      EXPECT_LT((h.centre - Centroid(scene.people[p])).norm(), 0.01);
    }
    // No spurious detection joined anyone.
    for (const PersonHypothesis& h : people) {
      for (size_t v = 0; v < h.person.size(); ++v) {
        for (int s : scene.spurious[v]) EXPECT_NE(h.person[v], s) << "view " << v;
      }
    }
  }
}

TEST(FindPeople, MoreViewsThenMoreAgreeingJointsComeFirst) {
  std::mt19937 rng(32);
  const Joints3dOptions options;
  const std::vector<Skeleton> two = {StandingPerson({-0.6, 0.4}, 0.3, &rng),
                                     StandingPerson({0.7, -0.5}, 2.0, &rng)};
  {
    // Person 1 in all four views, person 0 missed in view 2: person 1 first.
    const Scene scene = MakeScene(two, &rng, 1, {{0, 2}});
    const std::vector<PersonHypothesis> people =
        FindPeople(Triangulator(scene.cameras), scene.frame, options);
    ASSERT_EQ(people.size(), 2u);
    EXPECT_EQ(WhoIs(people[0], scene), 1);
    EXPECT_EQ(people[0].views, 4);
    EXPECT_EQ(WhoIs(people[1], scene), 0);
    EXPECT_EQ(people[1].views, 3);
    EXPECT_EQ(people[1].person[2], -1);
    PersonOptions most_views;
    EXPECT_EQ(ChooseSubject(people, most_views), 0);
  }
  {
    // Both in four views, person 0's wrists and ankles undetected in view 1:
    // person 1 has more agreeing joints and comes first.
    Scene scene = MakeScene(two, &rng, 1);
    for (int k : {4, 7, 10, 13}) scene.frame.views[1][scene.where[0][1]][k].confidence = 0;
    const std::vector<PersonHypothesis> people =
        FindPeople(Triangulator(scene.cameras), scene.frame, options);
    ASSERT_EQ(people.size(), 2u);
    EXPECT_EQ(WhoIs(people[0], scene), 1);
    EXPECT_EQ(people[0].agreeing, 4 * kNumKeypoints);
    EXPECT_EQ(WhoIs(people[1], scene), 0);
    EXPECT_EQ(people[1].views, 4);
    EXPECT_EQ(people[1].agreeing, 4 * kNumKeypoints - 4);
  }
}

TEST(FindPeople, ALeftRightSwapInOneViewStillJoinsThePerson) {
  std::mt19937 rng(33);
  const Joints3dOptions options;
  for (int swapped_view = 0; swapped_view < 4; ++swapped_view) {
    SCOPED_TRACE("swapped view " + std::to_string(swapped_view));
    Scene scene = MakeScene(TwoPeople(&rng), &rng, 1);
    Keypoints18& d = scene.frame.views[swapped_view][scene.where[0][swapped_view]];
    d = SwappedLeftRight(d);
    const std::vector<PersonHypothesis> people =
        FindPeople(Triangulator(scene.cameras), scene.frame, options);
    ASSERT_EQ(people.size(), 2u);
    for (const PersonHypothesis& h : people) {
      EXPECT_GE(WhoIs(h, scene), 0);
      EXPECT_EQ(h.views, 4);
    }
  }
}

TEST(FindPeople, TooFewViewsJointsOrConfidentDetectionsMakeNoPerson) {
  std::mt19937 rng(34);
  const Skeleton person = StandingPerson({0.2, -0.1}, 1.0, &rng);
  const Joints3dOptions options;
  const Scene scene = MakeScene({person}, &rng, 0);
  // Nothing detected anywhere.
  FrameDetections empty;
  empty.views.resize(4);
  EXPECT_TRUE(FindPeople(Triangulator(scene.cameras), empty, options).empty());
  // One camera cannot cross-check: no one; two can.
  {
    FrameDetections one;
    one.views = {scene.frame.views[0]};
    EXPECT_TRUE(FindPeople(Triangulator({scene.cameras[0]}), one, options).empty());
    FrameDetections two;
    two.views = {scene.frame.views[0], scene.frame.views[3]};
    const std::vector<PersonHypothesis> people =
        FindPeople(Triangulator({scene.cameras[0], scene.cameras[3]}), two, options);
    ASSERT_EQ(people.size(), 1u);
    EXPECT_EQ(people[0].views, 2);
    EXPECT_EQ(people[0].person, (std::vector<int>{0, 0}));
    EXPECT_LT((people[0].centre - Centroid(person)).norm(), 0.01);
  }
  // Only four joints detected in each view: below min_joints (5), unless it is lowered.
  {
    FrameDetections few = scene.frame;
    for (auto& view : few.views) {
      for (int k = 4; k < kNumKeypoints; ++k) view[0][k].confidence = 0;
    }
    EXPECT_TRUE(FindPeople(Triangulator(scene.cameras), few, options).empty());
    Joints3dOptions four = options;
    four.person.min_joints = 4;
    const std::vector<PersonHypothesis> people = FindPeople(Triangulator(scene.cameras), few, four);
    ASSERT_EQ(people.size(), 1u);
    EXPECT_EQ(people[0].views, 4);
    EXPECT_EQ(people[0].agreeing, 4 * 4);
    // The centre is the mean of the four joints used.
    const Eigen::Vector3d mean = (person[0] + person[1] + person[2] + person[3]) / 4;
    EXPECT_LT((people[0].centre - mean).norm(), 0.01);
  }
  // Detections below min_confidence are not used.
  {
    FrameDetections faint = scene.frame;
    for (auto& view : faint.views) {
      for (Keypoint2D& k : view[0]) k.confidence = 0.1;
    }
    EXPECT_TRUE(FindPeople(Triangulator(scene.cameras), faint, options).empty());
    Joints3dOptions lenient = options;
    lenient.min_confidence = 0.05;
    EXPECT_EQ(FindPeople(Triangulator(scene.cameras), faint, lenient).size(), 1u);
  }
  // The same person's detections from views that disagree (one view's
  // detection of someone 1.5 m away) do not make the wrong view join.
  {
    std::mt19937 other_rng(35);
    const Skeleton elsewhere = Moved(person, {1.5, 0, 0});
    FrameDetections mixed = scene.frame;
    mixed.views[2][0] = Detect(scene.cameras[2], elsewhere, 1.0, &other_rng);
    const std::vector<PersonHypothesis> people =
        FindPeople(Triangulator(scene.cameras), mixed, options);
    ASSERT_EQ(people.size(), 1u);
    EXPECT_EQ(people[0].views, 3);
    EXPECT_EQ(people[0].person, (std::vector<int>{0, 0, -1, 0}));
  }
}

TEST(ChooseSubject, TheRulePicksTheSubject) {
  std::mt19937 rng(36);
  const Joints3dOptions options;
  const Eigen::Vector2d a(-0.6, 0.5), b(0.7, -0.4);
  const Scene scene =
      MakeScene({StandingPerson(a, 0.0, &rng), StandingPerson(b, 3.0, &rng)}, &rng, 1);
  const std::vector<PersonHypothesis> people =
      FindPeople(Triangulator(scene.cameras), scene.frame, options);
  ASSERT_EQ(people.size(), 2u);
  // Nearest to a floor point: the person standing there, whatever the order found.
  PersonOptions nearest;
  nearest.rule = PersonRule::kNearest;
  nearest.near_xy = a + Eigen::Vector2d(0.2, 0.1);
  EXPECT_EQ(WhoIs(people[ChooseSubject(people, nearest)], scene), 0);
  nearest.near_xy = b - Eigen::Vector2d(0.1, 0.2);
  EXPECT_EQ(WhoIs(people[ChooseSubject(people, nearest)], scene), 1);
  // Nobody: −1, by either rule.
  EXPECT_EQ(ChooseSubject({}, nearest), -1);
  EXPECT_EQ(ChooseSubject({}, PersonOptions{}), -1);
}

TEST(ChooseSubject, NearestMeansOnTheFloorHeightAside) {
  // Hand-made hypotheses: the first stands 5 m up but right above the point;
  // the second is on the floor, 0.8 m away. On the floor the first is nearer.
  std::vector<PersonHypothesis> people(2);
  people[0].centre = Eigen::Vector3d(0.1, 0.0, 5.0);
  people[1].centre = Eigen::Vector3d(0.9, 0.0, 0.0);
  PersonOptions nearest;
  nearest.rule = PersonRule::kNearest;
  nearest.near_xy = Eigen::Vector2d(0.1, 0.0);
  EXPECT_EQ(ChooseSubject(people, nearest), 0);
  nearest.near_xy = Eigen::Vector2d(0.8, 0.1);
  EXPECT_EQ(ChooseSubject(people, nearest), 1);
  // Most views takes FindPeople's order: the first.
  EXPECT_EQ(ChooseSubject(people, PersonOptions{}), 0);
}

TEST(FollowSubject, EachViewFollowsTheSubjectsLastJoints) {
  std::mt19937 rng(37);
  const Joints3dOptions options;  // gate 60 px
  const Skeleton a = StandingPerson({-0.6, 0.4}, 0.5, &rng),
                 b = StandingPerson({0.8, -0.6}, -2.0, &rng);
  // The last frame's joints; since then both moved 3 cm (about 10 px).
  const Eigen::Vector3d step(0.03, -0.01, 0.0);
  const Scene scene = MakeScene({Moved(a, step), Moved(b, step)}, &rng, 2);
  const Triangulator triangulator(scene.cameras);
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, AllJoints(a), options), scene.where[0]);
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, AllJoints(b), options), scene.where[1]);
  // Only some of the subject's joints known: enough to follow.
  SubjectJoints some;
  for (int k : {1, 2, 5, 8, 11}) some[k] = a[k];
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, some, options), scene.where[0]);
  // A detection with left and right swapped still follows its person.
  {
    FrameDetections swapped = scene.frame;
    Keypoints18& d = swapped.views[3][scene.where[0][3]];
    d = SwappedLeftRight(d);
    EXPECT_EQ(FollowSubject(triangulator, swapped, AllJoints(a), options), scene.where[0]);
  }
  // Where the subject is not detected, that view follows no one (the other
  // person is far outside the gate).
  {
    const Scene missed = MakeScene({Moved(a, step), Moved(b, step)}, &rng, 1, {{0, 1}});
    std::vector<int> expected = missed.where[0];
    ASSERT_EQ(expected[1], -1);
    EXPECT_EQ(FollowSubject(triangulator, missed.frame, AllJoints(a), options), expected);
  }
  // A detection with fewer than three usable keypoints is not followed.
  {
    FrameDetections sparse = scene.frame;
    Keypoints18& d = sparse.views[0][scene.where[0][0]];
    for (int k = 2; k < kNumKeypoints; ++k) d[k].confidence = 0;
    std::vector<int> expected = scene.where[0];
    expected[0] = -1;
    EXPECT_EQ(FollowSubject(triangulator, sparse, AllJoints(a), options), expected);
  }
}

TEST(FollowSubject, NoOneBeyondTheGateAndNothingWithoutJoints) {
  std::mt19937 rng(38);
  Joints3dOptions options;
  const Skeleton a = StandingPerson({-0.6, 0.4}, 0.5, &rng),
                 b = StandingPerson({0.8, -0.6}, -2.0, &rng);
  const Scene scene = MakeScene({a, b}, &rng, 1);
  const Triangulator triangulator(scene.cameras);
  const std::vector<int> nobody(4, -1);
  // The subject's joints 0.7 m off (well over 60 px in every view, and far from the other person).
  const Skeleton off = Moved(a, {0.0, 0.7, 0.0});
  for (int v = 0; v < 4; ++v) {
    std::vector<double> d;
    for (int k = 0; k < kNumKeypoints; ++k) {
      d.push_back(
          (ProjectWorldPoint(scene.cameras[v], off[k]) - ProjectWorldPoint(scene.cameras[v], a[k]))
              .norm());
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    ASSERT_GT(d[d.size() / 2], 1.5 * options.person.gate_px) << "test setup: view " << v;
  }
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, AllJoints(off), options), nobody);
  // At the subject's own joints the detections lie about 1.2 px off (the
  // median of σ = 1 px noise): followed through a 60 px gate, not through a 0.5 px one.
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, AllJoints(a), options), scene.where[0]);
  options.person.gate_px = 0.5;
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, AllJoints(a), options), nobody);
  options.person.gate_px = 60;
  // No joints known, or no detections: no one.
  EXPECT_EQ(FollowSubject(triangulator, scene.frame, SubjectJoints{}, options), nobody);
  FrameDetections empty;
  empty.views.resize(4);
  EXPECT_EQ(FollowSubject(triangulator, empty, AllJoints(a), options), nobody);
}

}  // namespace
}  // namespace d3p
