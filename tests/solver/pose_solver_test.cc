// The solver on one view of the synthetic studio (the realtime runtime's
// case): the paper's ablation on synthetic cues (2D; + mask; + part
// orientations; + IUV; + temporal) as MPJPE and PA-MPJPE, exact cues, the
// joint limits, and the pose prior on a limb nothing observes.

#include "solver/pose_solver.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "tests/default_model_for_tests.h"
#include "tests/solver/solver_scene.h"

namespace d3p {
namespace {

// Root-relative (mid-hip) mean keypoint error, mm.
double Mpjpe(const std::array<Eigen::Vector3d, kNumKeypoints>& a,
             const std::array<Eigen::Vector3d, kNumKeypoints>& b) {
  const Eigen::Vector3d ra = 0.5 * (a[8] + a[11]), rb = 0.5 * (b[8] + b[11]);
  double sum = 0;
  for (int k = 0; k < kNumKeypoints; ++k) sum += ((a[size_t(k)] - ra) - (b[size_t(k)] - rb)).norm();
  return 1000 * sum / kNumKeypoints;
}

// After the best similarity transform of a onto b (Umeyama), mm.
double PaMpjpe(const std::array<Eigen::Vector3d, kNumKeypoints>& a,
               const std::array<Eigen::Vector3d, kNumKeypoints>& b) {
  Eigen::Matrix<double, 3, kNumKeypoints> x, y;
  for (int k = 0; k < kNumKeypoints; ++k) x.col(k) = a[size_t(k)], y.col(k) = b[size_t(k)];
  const Eigen::Matrix4d t = Eigen::umeyama(x, y, true);
  double sum = 0;
  for (int k = 0; k < kNumKeypoints; ++k)
    sum += ((t.topLeftCorner<3, 3>() * x.col(k) + t.topRightCorner<3, 1>()) - y.col(k)).norm();
  return 1000 * sum / kNumKeypoints;
}

class MonocularTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
    poses_ = test::CmuWalkPoses(*model_, 10, 4);
    if (poses_.empty()) GTEST_SKIP() << "shared CMU clip 02_01 absent";
    scene_ = std::make_unique<test::SolverScene>(*model_, poses_, 7, 800, 600);
    prior_ = ReadPosePrior(std::filesystem::path(D3P_SOURCE_DIR) / "data/pose_prior.json",
                           Skeleton::Default());
  }

  // The first frame's start: the truth moved 10 cm away from the camera and every
  // joint angle off by up to 0.15 rad (seeded).
  BodyParameters FirstStart() const {
    BodyParameters p = scene_->Truth(0);
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-0.15, 0.15);
    for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) p.pose[d] += u(rng);
    const Eigen::Vector3d centre = scene_->cameras()[0].cam_from_world.Inverse().translation;
    const Eigen::Vector3d away = (p.pose.head<3>() - centre).normalized();
    p.pose.head<3>() += 0.10 * away;
    p.pose = Skeleton::Default().Clamp(p.pose);
    return p;
  }

  struct Scores {
    double mpjpe = 0, pa_mpjpe = 0, ms = 0;
  };
  Scores Run(const test::CueOptions& cues, const PoseSolverOptions& options, bool temporal) {
    PoseSolver solver(*model_, &prior_, options);
    BodyEvaluator solved(*model_), truth(*model_);
    BodyParameters p = FirstStart();
    Scores s;
    for (size_t f = 0; f < poses_.size(); ++f) {
      FrameObservation obs = scene_->Observe(f, cues);
      if (temporal && f > 0) obs.previous_pose = p.pose;
      const PoseSolverSummary summary = solver.Solve(obs, &p);
      EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
      solved.EvaluateKeypoints(p);
      truth.EvaluateKeypoints(scene_->Truth(f));
      s.mpjpe += Mpjpe(solved.keypoints(), truth.keypoints()) / double(poses_.size());
      s.pa_mpjpe += PaMpjpe(solved.keypoints(), truth.keypoints()) / double(poses_.size());
      s.ms += 1e3 * summary.seconds / double(poses_.size());
    }
    return s;
  }

  const BodyModel* model_ = nullptr;
  std::vector<PoseVector> poses_;
  std::unique_ptr<test::SolverScene> scene_;
  PosePrior prior_;
};

TEST_F(MonocularTest, AblationOfTheCues) {
  test::CueOptions cues;
  cues.views = {0};
  cues.keypoint_sigma_px = 2;
  cues.masks = false;
  cues.orientation_sigma_rad = 0.05;
  PoseSolverOptions options;
  const Scores only_2d = Run(cues, options, false);
  cues.masks = true;
  const Scores with_mask = Run(cues, options, false);
  cues.orientations = true;
  const Scores with_3d = Run(cues, options, false);
  cues.iuv_samples = 200;
  const Scores with_iuv = Run(cues, options, false);
  const Scores with_temporal = Run(cues, options, true);
  std::printf("| cues (one view, 2 px, 0.05 rad) | MPJPE (mm) | PA-MPJPE (mm) | ms per frame |\n");
  const std::pair<const char*, Scores> rows[] = {{"2D", only_2d},
                                                 {"+ mask", with_mask},
                                                 {"+ 3D (part orientations)", with_3d},
                                                 {"+ IUV", with_iuv},
                                                 {"+ temporal", with_temporal}};
  for (const auto& [name, s] : rows)
    std::printf("| %s | %.1f | %.1f | %.1f |\n", name, s.mpjpe, s.pa_mpjpe, s.ms);
  // Each cue adds what one view cannot see: the silhouette the body's
  // extent, part orientations the limbs' depth, IUV the surface's twist.
  EXPECT_LT(with_mask.mpjpe, only_2d.mpjpe);
  EXPECT_LT(with_3d.mpjpe, with_mask.mpjpe);
  EXPECT_LT(with_iuv.mpjpe, with_3d.mpjpe);
  EXPECT_LT(with_iuv.pa_mpjpe, 0.5 * only_2d.pa_mpjpe);
  // At the paper's w_temporal the previous frame hardly weighs against these cues; it must not
  // hurt.
  EXPECT_LT(with_temporal.mpjpe, 1.02 * with_iuv.mpjpe);
}

TEST_F(MonocularTest, ExactCuesRecoverThePose) {
  test::CueOptions cues;
  cues.views = {0};
  cues.orientations = true;
  cues.iuv_samples = 200;
  const Scores exact = Run(cues, {}, true);
  std::printf("exact cues, all terms: MPJPE %.1f mm, PA-MPJPE %.1f mm\n", exact.mpjpe,
              exact.pa_mpjpe);
  EXPECT_LE(exact.mpjpe, 20);
}

TEST_F(MonocularTest, AHyperextendedTargetStaysWithinTheLimits) {
  const Skeleton& s = Skeleton::Default();
  // Cues of knees and elbows bent 20° the wrong way.
  std::vector<PoseVector> bent = {poses_[0]};
  for (const char* dof :
       {"left_knee_flexion", "right_knee_flexion", "left_elbow_flexion", "right_elbow_flexion"})
    bent[0][s.FindDof(dof)] = -0.35;
  test::SolverScene scene(*model_, bent, 7, 800, 600);
  test::CueOptions cues;
  cues.views = {0, 1};
  FrameObservation obs = scene.ObserveUnclamped(0, cues);
  PoseSolver solver(*model_, &prior_, {});
  BodyParameters p = scene.Truth(0);  // clamped: on the limits
  p.pose = s.Clamp(poses_[0]);
  solver.Solve(obs, &p);
  for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) {
    EXPECT_GE(p.pose[d], s.lower()[d] - 1e-9) << s.DofName(d);
    EXPECT_LE(p.pose[d], s.upper()[d] + 1e-9) << s.DofName(d);
  }
  // The knees end straight (on their limit), as near the cues as the limits allow.
  EXPECT_NEAR(p.pose[s.FindDof("left_knee_flexion")], 0, 0.05);
  EXPECT_NEAR(p.pose[s.FindDof("right_knee_flexion")], 0, 0.05);
}

TEST_F(MonocularTest, ThePriorPullsAnUnobservedArmToAPlausiblePose) {
  const Skeleton& s = Skeleton::Default();
  test::CueOptions cues;
  cues.views = {0};
  cues.masks = false;
  FrameObservation obs = scene_->Observe(0, cues);
  // Nothing observes the left arm.
  for (int k : {5, 6, 7}) obs.views[0].keypoints[size_t(k)].confidence = 0;
  const PosePriorPart* arm = nullptr;
  for (const PosePriorPart& part : prior_.parts) {
    if (part.name == "left_arm") arm = &part;
  }
  ASSERT_NE(arm, nullptr);
  const auto off_subspace = [&](const PoseVector& pose) {
    Eigen::VectorXd d(arm->dofs.size());
    for (size_t i = 0; i < arm->dofs.size(); ++i)
      d[Eigen::Index(i)] = pose[arm->dofs[i]] - arm->mean[Eigen::Index(i)];
    return (arm->ResidualMap() * d).norm();
  };
  BodyParameters start = scene_->Truth(0);
  // An implausible arm: raised forward, bent, twisted in, with the wrist bent back.
  start.pose[s.FindDof("left_shoulder_flexion")] = 1.2;
  start.pose[s.FindDof("left_shoulder_internal_rotation")] = -1.2;
  start.pose[s.FindDof("left_elbow_flexion")] = 0.2;
  start.pose[s.FindDof("left_forearm_pronation")] = 1.3;
  start.pose[s.FindDof("left_wrist_flexion")] = -1.1;
  BodyParameters with_prior = start, without = start;
  PoseSolver(*model_, &prior_, {}).Solve(obs, &with_prior);
  PoseSolver(*model_, nullptr, {}).Solve(obs, &without);
  std::printf(
      "left arm off the prior's subspace: start %.2f rad, solved with prior %.2f, without %.2f\n",
      off_subspace(start.pose), off_subspace(with_prior.pose), off_subspace(without.pose));
  EXPECT_LT(off_subspace(with_prior.pose), 0.5 * off_subspace(start.pose));
  EXPECT_GT(off_subspace(without.pose), 0.9 * off_subspace(start.pose));
}

}  // namespace
}  // namespace d3p

namespace d3p {
namespace {

// The first frame's shape from images: four views' 2D joints (σ 2 px) and
// masks, from the mean shape in the pose the joints give; the error of the
// solved shape (both bodies in the true pose) against the true shape, which
// plays the tape-measured fit of the same body.
class ShapeFromImagesTest : public MonocularTest {
 protected:
  // Mean vertex distance of a shape to the true one at rest, centroids aligned (mm).
  double ShapeError(const BodyParameters& shape) {
    BodyParameters a, b = scene_->shape();
    a.alpha = shape.alpha;
    a.beta = shape.beta;
    BodyEvaluator ea(*model_), eb(*model_);
    ea.Evaluate(a);
    eb.Evaluate(b);
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    const int n = model_->num_vertices();
    for (int i = 0; i < n; ++i) shift += (eb.vertices()[size_t(i)] - ea.vertices()[size_t(i)]) / n;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      sum += (ea.vertices()[size_t(i)] + shift - eb.vertices()[size_t(i)]).norm();
    return 1000 * sum / n;
  }
  BodyParameters MeanShapeStart() {
    BodyParameters p = scene_->Truth(0);
    p.alpha.setZero();
    p.beta.setZero();
    return p;
  }
};

TEST_F(ShapeFromImagesTest, AlternatingPoseAndShapeStepsRecoverTheShape) {
  test::CueOptions cues;
  cues.keypoint_sigma_px = 2;
  FrameObservation obs = scene_->Observe(0, cues);
  BodyParameters p = MeanShapeStart();
  const double before = ShapeError(p);
  ShapeAndPoseOptions options;
  options.solver.energy.mask.reverse = true;
  const PoseSolverSummary summary = SolveShapeAndPose(*model_, &prior_, obs, &p, options);
  const double after = ShapeError(p), posed = scene_->VertexError(p, scene_->Truth(0));
  std::printf(
      "shape from 4 views: mean shape %.1f mm from the truth, solved %.1f mm (posed body %.1f mm), "
      "%.0f ms\n",
      before, after, posed, 1e3 * summary.seconds);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LE(after, 20);
  EXPECT_LT(after, 0.65 * before);
}

// Four frames spread over the walk, their poses and one shape solved in turn:
// more of the body is seen, so the shape is better determined than from one.
TEST_F(ShapeFromImagesTest, SeveralFramesDetermineTheShapeBetterThanOne) {
  test::CueOptions cues;
  cues.keypoint_sigma_px = 2;
  const std::vector<size_t> picked = {0, 3, 6, 9};
  ASSERT_EQ(poses_.size(), 10u);
  std::vector<FrameObservation> frames;
  std::vector<std::vector<MaskField>> fields;  // the scene keeps only the last frame's
  std::vector<BodyParameters> starts;
  for (size_t f : picked) {
    frames.push_back(scene_->Observe(f, cues));
    fields.emplace_back();
    for (const ViewObservation& v : frames.back().views) fields.back().push_back(*v.mask);
    BodyParameters p = scene_->Truth(f);
    p.alpha.setZero();
    p.beta.setZero();
    starts.push_back(p);
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    for (size_t v = 0; v < frames[i].views.size(); ++v) frames[i].views[v].mask = &fields[i][v];
  }
  ShapeOverFramesOptions options;
  // Each frame alone, for comparison.
  double from_one = 0, one_ms = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    BodyParameters one = starts[i];
    const PoseSolverSummary single = SolveShapeAndPose(*model_, &prior_, frames[i], &one, options);
    from_one += ShapeError(one) / double(frames.size());
    one_ms += 1e3 * single.seconds / double(frames.size());
  }
  std::vector<BodyParameters> solved = starts;
  std::vector<size_t> kept;
  const PoseSolverSummary several =
      SolveShapeOverFrames(*model_, &prior_, frames, &solved, options, &kept);
  const double from_several = ShapeError(solved[0]);
  double posed = 0;
  for (size_t i = 0; i < picked.size(); ++i)
    posed += scene_->VertexError(solved[i], scene_->Truth(picked[i])) / double(picked.size());
  std::printf(
      "shape from 4 views: mean shape %.1f mm from the truth; one frame %.1f mm on average over "
      "the four (%.0f ms each), the four together %.1f mm (%.0f ms; posed bodies %.1f mm)\n",
      ShapeError(starts[0]), from_one, one_ms, from_several, 1e3 * several.seconds, posed);
  ASSERT_TRUE(several.IsSolutionUsable()) << several.BriefReport();
  EXPECT_EQ(kept.size(), picked.size());  // every start is near its truth: none fits far worse
  for (const BodyParameters& p : solved) {
    EXPECT_EQ(p.alpha, solved[0].alpha);
    EXPECT_EQ(p.beta, solved[0].beta);
  }
  EXPECT_LE(from_several, 20);
  EXPECT_LT(from_several, from_one);
}

// An arm held out from the body that no keypoint observes, started hanging
// against the trunk: there, every vertex of the arm projects inside the
// silhouettes, so the one-way mask term has nothing to say; the reverse term
// sees the silhouettes' arm beyond the model and pulls the arm out to it.
TEST_F(ShapeFromImagesTest, TheReverseMaskTermFindsAnArmTheModelDoesNotReach) {
  const Skeleton& s = Skeleton::Default();
  std::vector<PoseVector> raised = {poses_[0]};
  raised[0][s.FindDof("left_shoulder_abduction")] = 1.3;
  raised[0][s.FindDof("left_elbow_flexion")] = 0.3;
  test::SolverScene scene(*model_, raised, 7, 800, 600);
  test::CueOptions cues;
  FrameObservation obs = scene.Observe(0, cues);
  for (ViewObservation& v : obs.views) {
    for (int k : {6, 7}) v.keypoints[size_t(k)].confidence = 0;  // left elbow and wrist unseen
  }
  BodyParameters start = scene.Truth(0);
  start.pose[s.FindDof("left_shoulder_abduction")] = 1.0;
  PoseSolverOptions options;
  options.energy.mask.voxel_m = 0.03;  // the rim is found among the samples: denser reaches further
  BodyParameters one_way = start, both_ways = start;
  PoseSolver(*model_, &prior_, options).Solve(obs, &one_way);
  options.energy.mask.reverse = true;
  PoseSolver(*model_, &prior_, options).Solve(obs, &both_ways);
  BodyEvaluator e(*model_), truth(*model_);
  truth.EvaluateKeypoints(scene.Truth(0));
  const auto wrist_error = [&](const BodyParameters& p) {
    e.EvaluateKeypoints(p);
    return 1000 * (e.keypoints()[7] - truth.keypoints()[7]).norm();
  };
  std::printf(
      "unseen left wrist: start %.0f mm from the truth; one-way mask term %.0f mm, both ways %.0f "
      "mm\n",
      wrist_error(start), wrist_error(one_way), wrist_error(both_ways));
  EXPECT_GT(wrist_error(one_way), 0.8 * wrist_error(start));
  EXPECT_LT(wrist_error(both_ways), 0.2 * wrist_error(start));
}

}  // namespace
}  // namespace d3p
