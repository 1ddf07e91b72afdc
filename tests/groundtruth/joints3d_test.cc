// The sequence pipeline on the synthetic studio: outliers excluded, swaps
// repaired, the subject followed among other people, short gaps filled, all
// against the known truth, beside plain all-views DLT in the same run.

#include "groundtruth/joints3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <filesystem>
#include <random>

#include "core/error.h"
#include "simulation/studio.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

using simulation::Skeleton18;

struct Scores {
  int observations = 0, outliers = 0, outliers_used = 0;
  int swaps = 0, swaps_repaired = 0, false_repairs = 0, view_frames = 0;
  int associated = 0, association_errors = 0;
  double error_mm = 0, dlt_error_mm = 0;
  int valid = 0, joints = 0, dlt_points = 0;
  double exclusion() const {
    return outliers ? 1 - static_cast<double>(outliers_used) / outliers : 1;
  }
};

Scores Score(const std::vector<Camera>& cameras, const std::vector<Skeleton18>& subject,
             const std::vector<FrameDetections>& detections,
             const simulation::DetectionTruth& truth, const std::vector<FrameJoints>& out,
             const Joints3dOptions& options) {
  Scores s;
  const Triangulator triangulator(cameras);
  const unsigned char limbs = kSwapArms | kSwapLegs;
  for (size_t f = 0; f < out.size(); ++f) {
    for (size_t v = 0; v < cameras.size(); ++v) {
      ++s.view_frames;
      if (truth.subject[f][v] < 0) continue;
      if (out[f].person[v] == truth.subject[f][v]) {
        ++s.associated;
      } else {
        ++s.association_errors;
        continue;
      }
      // A swapped group must be repaired where it shows: where at least two
      // of its left/right pairs lie more than twice the threshold apart in
      // the image (in a side view the limbs overlap, and a swap is harmless).
      unsigned char visible = 0;
      for (unsigned char group : {kSwapArms, kSwapLegs}) {
        if (!(truth.swapped[f][v] & group)) continue;
        int apart = 0;
        for (int k = 0; k < kNumKeypoints; ++k) {
          const int partner = SwappedKeypoint(k, group);
          if (partner <= k) continue;
          const Eigen::Vector2d a = ProjectWorldPoint(cameras[v], subject[f][k]),
                                b = ProjectWorldPoint(cameras[v], subject[f][partner]);
          apart += (a - b).norm() > 2 * options.cross_validation.threshold_px;
        }
        if (apart >= 2) visible |= group;
      }
      if (visible) {
        ++s.swaps;
        const unsigned char repaired = out[f].swapped[v] & limbs;
        s.swaps_repaired +=
            (repaired & visible) == visible && (repaired & ~truth.swapped[f][v]) == 0;
      }
      if (!truth.swapped[f][v]) s.false_repairs += out[f].swapped[v] != 0;
      // The outlier bits, moved with any swap repaired.
      std::uint32_t outliers = 0;
      for (int k = 0; k < kNumKeypoints; ++k)
        outliers |= ((truth.outliers[f][v] >> SwappedKeypoint(k, out[f].swapped[v])) & 1u) << k;
      for (int k = 0; k < kNumKeypoints; ++k) {
        if (!(outliers >> k & 1)) continue;
        ++s.outliers;
        s.outliers_used += out[f].joints[k].views_used >> v & 1;
      }
    }
    for (int k = 0; k < kNumKeypoints; ++k) {
      ++s.joints;
      const JointEstimate& j = out[f].joints[k];
      if (j.valid()) {
        ++s.valid;
        s.error_mm += 1000 * (j.point - subject[f][k]).norm();
      }
      // Plain DLT over every view's detection of the subject (told by the truth).
      std::vector<ViewRay> rays;
      for (size_t v = 0; v < cameras.size(); ++v) {
        if (truth.subject[f][v] < 0) continue;
        const Keypoint2D& d = detections[f].views[v][truth.subject[f][v]][k];
        if (options.Uses(d)) rays.push_back(triangulator.Ray(static_cast<int>(v), {d.x, d.y}, 2));
      }
      const JointEstimate dlt = AllViewsDlt(triangulator, rays);
      if (dlt.valid()) {
        ++s.dlt_points;
        s.dlt_error_mm += 1000 * (dlt.point - subject[f][k]).norm();
      }
    }
  }
  s.error_mm /= std::max(1, s.valid);
  s.dlt_error_mm /= std::max(1, s.dlt_points);
  return s;
}

void ExpectTheIssuesAims(const std::vector<Skeleton18>& subject, const char* what) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  simulation::DetectionNoiseOptions noise;  // σ 2 px, 10% outliers of 50-200 px, 5% missed
  noise.swap_view = 2;
  simulation::DetectionTruth truth;
  const std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {subject}, noise, &truth);
  const Joints3dOptions options;
  const std::vector<FrameJoints> out = TriangulateSequence(cameras, detections, options);
  const Scores s = Score(cameras, subject, detections, truth, out, options);
  std::printf(
      "%s: %d frames; outliers excluded %.1f%% (%d of %d); swaps repaired %d of %d, false %d; "
      "joints valid %.1f%%; "
      "mean 3D error %.2f mm, plain all-views DLT %.2f mm\n",
      what, static_cast<int>(out.size()), 100 * s.exclusion(), s.outliers - s.outliers_used,
      s.outliers, s.swaps_repaired, s.swaps, s.false_repairs, 100.0 * s.valid / s.joints,
      s.error_mm, s.dlt_error_mm);
  std::printf("%s", Summarize(out).BriefReport().c_str());
  EXPECT_EQ(s.association_errors, 0);
  EXPECT_GE(s.exclusion(), 0.95);
  EXPECT_GT(s.swaps, 20);
  EXPECT_GE(s.swaps_repaired, 0.95 * s.swaps);
  EXPECT_LE(s.false_repairs, 0.01 * s.view_frames);
  EXPECT_GE(s.valid, 0.97 * s.joints);
  EXPECT_LE(s.error_mm, 10.0);
  EXPECT_GT(s.dlt_error_mm, 3 * s.error_mm);
  ::testing::Test::RecordProperty("mean_error_mm", std::to_string(s.error_mm));
  ::testing::Test::RecordProperty("dlt_mean_error_mm", std::to_string(s.dlt_error_mm));
}

TEST(Joints3d, WalkingFigureMeetsTheAccuracyAims) {
  ExpectTheIssuesAims(simulation::WalkingFigure(300, 50), "walking figure");
}

TEST(Joints3d, BodyModelDrivenByACmuClipMeetsTheAccuracyAims) {
  const auto data = test::DataDir();
  const BodyModel* model = test::DefaultBodyModelForTests();
  const std::filesystem::path bvh = data ? *data / "cmu_mocap/cmu_mb_skeleton/02_01.bvh" : "";
  if (!model || !data || !std::filesystem::exists(bvh))
    GTEST_SKIP() << "needs the default body model and " << bvh;
  ExpectTheIssuesAims(simulation::BodyModelMotion(*model, bvh, 160, 2),
                      "CMU 02_01 walk on the body model");
}

// A second real person and spurious one-view detections: the rule picks the
// subject, and the subject is followed through the sequence.
TEST(Joints3d, TheChosenPersonIsFollowedAmongOthers) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<Skeleton18> subject = simulation::WalkingFigure(200, 50),
                                other = simulation::WalkingFigure(200, 50, 2.5);
  simulation::DetectionNoiseOptions noise;
  noise.spurious_rate = 0.3;
  for (int chosen = 0; chosen < 2; ++chosen) {
    const std::vector<Skeleton18>& first = chosen ? other : subject;
    const std::vector<Skeleton18>& second = chosen ? subject : other;
    simulation::DetectionTruth truth;
    const std::vector<FrameDetections> detections =
        simulation::SimulateDetections(cameras, {first, second}, noise, &truth);
    Joints3dOptions options;
    options.person.rule = PersonRule::kNearest;
    options.person.near_xy = first[0][1].head<2>();
    const std::vector<FrameJoints> out = TriangulateSequence(cameras, detections, options);
    const Scores s = Score(cameras, first, detections, truth, out, options);
    EXPECT_EQ(s.association_errors, 0)
        << "person " << chosen << ": " << s.associated << " view-frames right";
    EXPECT_GT(s.associated, 700);
    EXPECT_LE(s.error_mm, 10.0);
  }
}

// A subject's face as a real recording gives it: the two cameras it faces
// most see the nose and eyes well; the two behind see them at confidence
// 0.05-0.15, below the gate, except in the first 10 frames, where they
// detect the back of the head instead (confidence 0.5), a second pair of
// views that agree with each other and, in some frames, with one of the
// front views (a triple the paper's rule accepts). The paper's rule finds
// the face only where such a triple or an earlier joint allows; lone pairs
// and the tracks of agreeing pairs find it wherever the two front views see
// it, and keep to the face where the back of the head competes.
TEST(Joints3d, FaceJointsThatOnlyTwoViewsSeeAreFound) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<Skeleton18> subject = simulation::WalkingFigure(120, 50);
  simulation::DetectionNoiseOptions noise;
  noise.outlier_rate = 0.02;
  simulation::DetectionTruth truth;
  std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {subject}, noise, &truth);
  const std::array<int, 3> face = {0, 14, 15};  // nose, eyes (the ears show from behind too)
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> low(0.05, 0.15), jitter(-3, 3);
  // Per frame and face joint: whether both front views hold a usable detection
  // that is no outlier (without both, nothing can triangulate it).
  std::vector<std::array<bool, 3>> seen_by_the_front(detections.size());
  const Joints3dOptions defaults;
  for (size_t f = 0; f < detections.size(); ++f) {
    const Skeleton18& body = subject[f];
    const Eigen::Vector3d ears = 0.5 * (body[16] + body[17]);
    Eigen::Vector3d facing = body[0] - ears;
    facing.z() = 0;
    facing.normalize();
    // The cameras ranked by how much the face turns to them.
    std::vector<std::pair<double, size_t>> rank;
    for (size_t v = 0; v < cameras.size(); ++v) {
      const Eigen::Vector3d centre = cameras[v].cam_from_world.Inverse().translation;
      rank.push_back({facing.dot((centre - body[0]).normalized()), v});
    }
    std::sort(rank.begin(), rank.end());
    for (size_t i = 0; i < face.size(); ++i) {
      bool both = true;
      for (size_t r = 2; r < 4; ++r) {
        const size_t v = rank[r].second;
        both &= truth.subject[f][v] >= 0 && !(truth.outliers[f][v] >> face[i] & 1) &&
                defaults.Uses(detections[f].views[v][size_t(truth.subject[f][v])][size_t(face[i])]);
      }
      seen_by_the_front[f][i] = both;
    }
    for (size_t r = 0; r < 2; ++r) {
      const size_t v = rank[r].second;
      if (detections[f].views[v].empty()) continue;
      Keypoints18& k = detections[f].views[v][0];
      for (int j : face) {
        if (f < 10) {
          const Eigen::Vector2d p = ProjectWorldPoint(cameras[v], ears - 0.09 * facing);
          k[size_t(j)] = {p.x() + jitter(rng), p.y() + jitter(rng), 0.5};
        } else {
          k[size_t(j)].confidence = low(rng);
        }
      }
    }
  }
  struct Result {
    double found = 0;            // share of face joint-frames with a point
    double from_detections = 0;  // … triangulated in that frame (not interpolated)
    double worst_face_mm = 0;    // the largest of the face joints' mean errors
    double other_mm = 0;         // mean error of the other joints
    int beside_the_rule = 0;     // pair-decided joints that three views agree on
  };
  auto run = [&](bool lone_pairs_and_tracks, const char* what) {
    Joints3dOptions options;
    options.cross_validation.two_views = lone_pairs_and_tracks;
    options.track_pairs = lone_pairs_and_tracks;
    const std::vector<FrameJoints> out = TriangulateSequence(cameras, detections, options);
    std::array<double, 3> face_error{};
    std::array<int, 3> face_found{};
    double other_error = 0;
    int other_found = 0, from_detections = 0, face_total = 0, seen = 0, seen_found = 0;
    Result r;
    for (size_t f = 0; f < out.size(); ++f) {
      for (int k = 0; k < kNumKeypoints; ++k) {
        const JointEstimate& j = out[f].joints[size_t(k)];
        const auto at = std::find(face.begin(), face.end(), k);
        const bool is_face = at != face.end();
        // Where three views agree the paper's rule decides.
        if (j.status == JointStatus::kTwoViews || j.status == JointStatus::kPreviousFrame) {
          int agreeing = 0;
          for (size_t v = 0; v < cameras.size(); ++v)
            agreeing += j.reprojection_error_px[v] <= options.cross_validation.threshold_px;
          r.beside_the_rule += agreeing >= 3;
        }
        if (is_face) {
          ++face_total;
          const size_t i = size_t(at - face.begin());
          seen += seen_by_the_front[f][i];
          if (j.valid() && j.status != JointStatus::kInterpolated) {
            ++from_detections;
            seen_found += seen_by_the_front[f][i];
          }
        }
        if (!j.valid()) continue;
        const double e = 1000 * (j.point - subject[f][size_t(k)]).norm();
        if (is_face) {
          face_error[size_t(at - face.begin())] += e;
          ++face_found[size_t(at - face.begin())];
        } else {
          other_error += e;
          ++other_found;
        }
      }
    }
    for (size_t i = 0; i < face.size(); ++i) {
      face_error[i] /= std::max(1, face_found[i]);
      r.worst_face_mm = std::max(r.worst_face_mm, face_error[i]);
      r.found += face_found[i];
    }
    r.found /= face_total;
    r.from_detections = double(from_detections) / face_total;
    r.other_mm = other_error / std::max(1, other_found);
    std::printf(
        "%s: face joints found in %.1f%% of frames, %.1f%% from that frame's detections (both "
        "front views see the joint in %.1f%%, and %.1f%% of those are triangulated); mean error "
        "nose %.1f, eyes %.1f and %.1f mm, the other joints %.1f mm\n%s",
        what, 100 * r.found, 100 * r.from_detections, 100.0 * seen / face_total,
        100.0 * seen_found / std::max(1, seen), face_error[0], face_error[1], face_error[2],
        r.other_mm, Summarize(out).BriefReport().c_str());
    return r;
  };
  const Result paper = run(false, "the paper's rule");
  const Result full = run(true, "with lone pairs and tracks");
  EXPECT_GE(full.found, 0.95);
  EXPECT_GT(full.from_detections, paper.from_detections + 0.3);
  EXPECT_LE(full.worst_face_mm, 2 * full.other_mm);
  EXPECT_EQ(full.beside_the_rule, 0);
}

TEST(Joints3d, ShortGapsAreInterpolatedAndLongOnesStayMissing) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  const std::vector<Skeleton18> subject = simulation::WalkingFigure(120, 50);
  simulation::DetectionNoiseOptions noise;
  noise.outlier_rate = noise.miss_rate = 0;
  noise.sigma_px = 1;
  std::vector<FrameDetections> detections =
      simulation::SimulateDetections(cameras, {subject}, noise);
  const int wrist = 7;
  auto hide = [&](int from, int to) {
    for (int f = from; f <= to; ++f) {
      for (auto& view : detections[f].views) view[0][wrist].confidence = 0;
    }
  };
  hide(40, 43);  // 4 frames
  hide(70, 89);  // 20 frames
  Joints3dOptions options;
  options.repair.max_gap_frames = 5;
  const std::vector<FrameJoints> out = TriangulateSequence(cameras, detections, options);
  for (int f = 40; f <= 43; ++f) {
    EXPECT_EQ(out[f].joints[wrist].status, JointStatus::kInterpolated) << f;
    EXPECT_LT((out[f].joints[wrist].point - subject[f][wrist]).norm(), 0.05) << f;
  }
  for (int f = 70; f <= 89; ++f) EXPECT_EQ(out[f].joints[wrist].status, JointStatus::kMissing) << f;
  EXPECT_EQ(out[39].joints[wrist].status, JointStatus::kAllViews);
  EXPECT_EQ(out[90].joints[wrist].status, JointStatus::kAllViews);
  const Joints3dSummary summary = Summarize(out);
  EXPECT_NEAR(summary.joints[wrist].share[static_cast<int>(JointStatus::kInterpolated)], 4.0 / 120,
              1e-12);
  EXPECT_NEAR(summary.joints[wrist].share[static_cast<int>(JointStatus::kMissing)], 20.0 / 120,
              1e-12);
}

TEST(Joints3d, SwapGroupsExchangeLeftAndRight) {
  Keypoints18 k{};
  for (int i = 0; i < kNumKeypoints; ++i) k[i] = {static_cast<double>(i), 0, 1};
  const Keypoints18 legs = SwapLeftRight(k, kSwapLegs);
  EXPECT_EQ(legs[8].x, 11);
  EXPECT_EQ(legs[13].x, 10);
  EXPECT_EQ(legs[2].x, 2);
  const Keypoints18 all = SwapLeftRight(k, kSwapArms | kSwapLegs | kSwapFace);
  EXPECT_EQ(all[5].x, 2);
  EXPECT_EQ(all[17].x, 16);
  EXPECT_EQ(all[0].x, 0);
  EXPECT_EQ(all[1].x, 1);
  for (int i = 0; i < kNumKeypoints; ++i)
    EXPECT_EQ(SwapLeftRight(all, kSwapArms | kSwapLegs | kSwapFace)[i].x, i);
}

TEST(Joints3d, BadSequencesAreErrors) {
  const std::vector<Camera> cameras = simulation::StudioCameras();
  std::vector<FrameDetections> frames =
      simulation::SimulateDetections(cameras, {simulation::WalkingFigure(5, 50)}, {});
  frames[3].views.pop_back();
  try {
    TriangulateSequence(cameras, frames, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3: detections for 3 views, 4 cameras"),
              std::string::npos)
        << e.what();
  }
  frames = simulation::SimulateDetections(cameras, {simulation::WalkingFigure(5, 50)}, {});
  frames[2].frame = 1;
  EXPECT_THROW(TriangulateSequence(cameras, frames, {}), Error);
  Joints3dOptions bad;
  bad.cross_validation.threshold_px = -1;
  EXPECT_THROW(TriangulateSequence(cameras, frames, bad), Error);
}

}  // namespace
}  // namespace d3p
