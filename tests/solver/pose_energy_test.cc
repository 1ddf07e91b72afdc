// Every term of the pose energy against central finite differences, on a
// frame of the synthetic studio (the body away from its cues, so that every
// term has residuals), with the shape free; a checker that accepts a
// Jacobian with its sign flipped would be no check, so that is tested too.

#include "solver/pose_energy.h"

#include <gtest/gtest.h>

#include <numbers>

#include "solver/pose_prior.h"
#include "tests/default_model_for_tests.h"
#include "tests/solver/solver_scene.h"

namespace d3p {
namespace {

struct Block {
  EnergyTerm term;
  Eigen::VectorXd r;
  Eigen::MatrixXd j;
};

class Collect final : public ResidualSink {
 public:
  void Add(EnergyTerm term, double, const Residual& r, const Rows& j) override {
    blocks.push_back({term, r, j});
  }
  std::vector<Block> blocks;
};

// Residuals stacked in block order.
Eigen::VectorXd Stack(const std::vector<Block>& blocks, Eigen::MatrixXd* j = nullptr) {
  Eigen::Index rows = 0;
  for (const Block& b : blocks) rows += b.r.size();
  Eigen::VectorXd r(rows);
  if (j) j->resize(rows, blocks.empty() ? 0 : blocks[0].j.cols());
  rows = 0;
  for (const Block& b : blocks) {
    r.segment(rows, b.r.size()) = b.r;
    if (j) j->middleRows(rows, b.r.size()) = b.j;
    rows += b.r.size();
  }
  return r;
}

// Largest relative difference between J·e_k (scaled by `sign`) and the
// central difference, over every unknown k; NaN where the residual layout
// changed within the step.
double WorstJacobianError(PoseEnergy& energy, const BodyParameters& at, double sign) {
  Collect c0;
  energy.Evaluate(at, &c0, nullptr);
  Eigen::MatrixXd j;
  Stack(c0.blocks, &j);
  j *= sign;
  const Eigen::VectorXd x = energy.Pack(at);
  double worst = 0;
  std::vector<Eigen::VectorXd> numeric_columns;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = 1e-6;
    BodyParameters plus = at, minus = at;
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    energy.Unpack(xp, &plus);
    energy.Unpack(xm, &minus);
    Collect cp, cm;
    energy.Evaluate(plus, &cp, nullptr);
    energy.Evaluate(minus, &cm, nullptr);
    const Eigen::VectorXd rp = Stack(cp.blocks), rm = Stack(cm.blocks);
    if (rp.size() != j.rows() || rm.size() != j.rows()) return NAN;
    const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
    numeric_columns.push_back(numeric);
  }
  // Relative to the column, or to a thousandth of the largest column for
  // unknowns the residuals hardly depend on (where differences are noise).
  double largest = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k) largest = std::max(largest, j.col(k).norm());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const Eigen::VectorXd& numeric = numeric_columns[size_t(k)];
    const double scale = std::max({1e-3 * largest, numeric.norm(), j.col(k).norm()});
    worst = std::max(worst, (numeric - j.col(k)).norm() / scale);
  }
  return worst;
}

class PoseEnergyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
    poses_ = test::CmuWalkPoses(*model_, 2, 20);
    if (poses_.empty()) GTEST_SKIP() << "shared CMU clip 02_01 absent";
    scene_ = std::make_unique<test::SolverScene>(*model_, poses_, 11, 400, 300);
    test::CueOptions cues;
    cues.keypoint_sigma_px = 3;
    cues.orientations = true;
    cues.orientation_sigma_rad = 0.1;
    cues.iuv_samples = 60;
    frame_ = scene_->Observe(0, cues);
    frame_.previous_pose = poses_[1];
    // Away from the truth: another frame's pose, a shifted root, another shape, limits broken.
    at_ = scene_->Truth(1);
    at_.pose.head<3>() += Eigen::Vector3d(0.04, -0.03, 0.02);
    at_.alpha *= 0.5;
    at_.beta *= -0.5;
    const Skeleton& s = Skeleton::Default();
    at_.pose[s.FindDof("left_elbow_flexion")] = -0.2;
    at_.pose[s.FindDof("right_knee_flexion")] = s.upper()[s.FindDof("right_knee_flexion")] + 0.1;
    // No angle exactly on a limit (a step there would switch the limit term on or off).
    for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) {
      if (std::abs(at_.pose[d] - s.lower()[d]) < 1e-4) at_.pose[d] = s.lower()[d] + 1e-3;
      if (std::abs(at_.pose[d] - s.upper()[d]) < 1e-4) at_.pose[d] = s.upper()[d] - 1e-3;
    }
    std::vector<PoseVector> learn;
    for (int i = 0; i < 40; ++i) learn.push_back(poses_[size_t(i % 2)] * (0.5 + 0.02 * i));
    prior_ = LearnPosePrior(s, learn, {}, "test");
  }

  // Only `term` weighted (its outer weight kept), the shape free unless `shape`.
  double Check(EnergyTerm term, double sign, ShapeUnknowns shape = ShapeUnknowns::kFree) {
    PoseEnergyOptions options;
    options.shape = shape;
    // The blocks' Jacobians are exact without a robust loss; with one, the
    // solver's rows are the IRLS approximation (GradientMatchesTheEnergy checks it).
    options.keypoint_loss.loss = RobustLoss::kTrivial;
    options.mask.reverse = true;
    EnergyWeights& w = options.weights;
    const EnergyWeights paper;
    w = EnergyWeights{};
    w.keypoints_2d = w.orientation_3d = w.iuv = w.mask = w.mask_reverse = 0;
    w.pose_prior = w.limits = w.shape_prior = w.temporal = 0;
    switch (term) {
      case EnergyTerm::kKeypoints2d:
        w.keypoints_2d = paper.keypoints_2d;
        break;
      case EnergyTerm::kMask:
        w.mask = paper.mask;
        break;
      case EnergyTerm::kMaskReverse:
        w.mask_reverse = paper.mask_reverse;
        break;
      case EnergyTerm::kOrientation:
        w.orientation_3d = paper.orientation_3d;
        break;
      case EnergyTerm::kIuv:
        w.iuv = paper.iuv;
        break;
      case EnergyTerm::kPosePrior:
        w.pose_prior = paper.pose_prior;
        break;
      case EnergyTerm::kLimits:
        w.limits = paper.limits;
        break;
      case EnergyTerm::kShapePrior:
        w.shape_prior = paper.shape_prior;
        break;
      case EnergyTerm::kTemporal:
        w.temporal = paper.temporal;
        break;
    }
    PoseEnergy energy(*model_, &prior_, options);
    energy.SetFrame(frame_);
    TermCosts costs{};
    energy.Evaluate(at_, nullptr, &costs);
    EXPECT_GT(costs[size_t(term)], 0) << EnergyTermName(term) << " has no residuals here";
    return WorstJacobianError(energy, at_, sign);
  }

  const BodyModel* model_ = nullptr;
  std::vector<PoseVector> poses_;
  std::unique_ptr<test::SolverScene> scene_;
  FrameObservation frame_;
  BodyParameters at_;
  PosePrior prior_;
};

TEST_F(PoseEnergyTest, EveryTermsJacobianMatchesFiniteDifferences) {
  for (int t = 0; t < kNumEnergyTerms; ++t) {
    const EnergyTerm term = EnergyTerm(t);
    const double error = Check(term, 1);
    EXPECT_LT(error, 1e-4) << EnergyTermName(term);
  }
}

// With the shape fixed the IUV term blends its corners' influences per joint (a separate path).
TEST_F(PoseEnergyTest, TheIuvTermsPoseOnlyJacobianMatchesFiniteDifferences) {
  EXPECT_LT(Check(EnergyTerm::kIuv, 1, ShapeUnknowns::kFixed), 1e-4);
  EXPECT_GT(Check(EnergyTerm::kIuv, -1, ShapeUnknowns::kFixed), 1.0);
}

TEST_F(PoseEnergyTest, AFlippedJacobianFailsTheCheck) {
  for (int t = 0; t < kNumEnergyTerms; ++t) {
    const EnergyTerm term = EnergyTerm(t);
    const double error = Check(term, -1);
    EXPECT_GT(error, 1.0) << EnergyTermName(term);
  }
}

// With the robust loss on (and every term), 2 Jᵀr of the solver's rows is the
// gradient of E: the IRLS rows are right where it matters for the step.
TEST_F(PoseEnergyTest, GradientMatchesTheEnergy) {
  PoseEnergyOptions options;
  options.shape = ShapeUnknowns::kFree;
  options.keypoint_loss.scale = 0.002;  // about 2 px at this focal length: outliers exist
  options.mask.reverse = true;
  PoseEnergy energy(*model_, &prior_, options);
  energy.SetFrame(frame_);
  Collect c;
  energy.Evaluate(at_, &c, nullptr);
  Eigen::MatrixXd j;
  const Eigen::VectorXd r = Stack(c.blocks, &j);
  const Eigen::VectorXd gradient = 2 * j.transpose() * r;
  const Eigen::VectorXd x = energy.Pack(at_);
  Eigen::VectorXd numeric(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const double h = 1e-6;
    BodyParameters plus = at_, minus = at_;
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    energy.Unpack(xp, &plus);
    energy.Unpack(xm, &minus);
    numeric[k] =
        (energy.Evaluate(plus, nullptr, nullptr) - energy.Evaluate(minus, nullptr, nullptr)) /
        (2 * h);
  }
  EXPECT_LT((numeric - gradient).norm(), 1e-4 * gradient.norm());
  EXPECT_GT((numeric + gradient).norm(), gradient.norm());
}

TEST_F(PoseEnergyTest, TermCostsAddUpToTheEnergy) {
  PoseEnergyOptions options;
  PoseEnergy energy(*model_, &prior_, options);
  energy.SetFrame(frame_);
  TermCosts costs{};
  Collect c;
  const double e = energy.Evaluate(at_, &c, &costs);
  double sum = 0, blocks = 0;
  for (double t : costs) sum += t;
  for (const Block& b : c.blocks) blocks += b.r.squaredNorm();
  EXPECT_NEAR(e, sum, 1e-12 * e);
  // Without robust losses active (the start is within 10 px), ρ(s) = s: ½-free sums agree.
  EXPECT_GT(e, 0);
  EXPECT_LE(blocks, e * (1 + 1e-9));
}

// A camera turned to face away from the body (half a turn about its own
// vertical axis) sees every point behind it: no image term may use them.
TEST_F(PoseEnergyTest, PointsBehindTheCameraTakePartInNoImageTerm) {
  FrameObservation away = frame_;
  away.views.resize(1);
  const Eigen::Quaterniond half_turn(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()));
  Rigid3d& pose = away.views[0].camera.cam_from_world;
  pose.rotation = half_turn * pose.rotation;
  pose.translation = half_turn * pose.translation;
  PoseEnergyOptions options;
  options.mask.reverse = true;
  PoseEnergy energy(*model_, &prior_, options);
  for (const FrameObservation* frame : {&frame_, &away}) {
    energy.SetFrame(*frame);
    TermCosts costs{};
    Collect c;
    energy.Evaluate(at_, &c, &costs);
    int image_blocks = 0;
    for (const Block& b : c.blocks) {
      image_blocks += b.term == EnergyTerm::kKeypoints2d || b.term == EnergyTerm::kIuv ||
                      b.term == EnergyTerm::kMask || b.term == EnergyTerm::kMaskReverse;
    }
    if (frame == &frame_) {
      EXPECT_GT(image_blocks, 100);
      EXPECT_GT(costs[size_t(EnergyTerm::kKeypoints2d)], 0);
    } else {
      EXPECT_EQ(image_blocks, 0);
      EXPECT_EQ(costs[size_t(EnergyTerm::kKeypoints2d)] + costs[size_t(EnergyTerm::kIuv)] +
                    costs[size_t(EnergyTerm::kMask)] + costs[size_t(EnergyTerm::kMaskReverse)],
                0);
      EXPECT_GT(costs[size_t(EnergyTerm::kOrientation)], 0);  // directions need no projection
    }
  }
}

}  // namespace
}  // namespace d3p
