// Multi-view pose solving on the synthetic studio with known answers: a CMU
// walk retargeted to the default body with an ANSUR-like shape, the studio's
// four cameras, silhouettes rendered by the label renderer, 2D joints with
// the studio's noise model (σ 2 px, 10% outliers, left/right swaps in one
// view) triangulated and cross-validated; the body solved with the shape
// fixed (the tape-measured case), with and without the mask term.

#include "groundtruth/pose_sequence.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "groundtruth/joints3d.h"
#include "simulation/studio.h"
#include "solver/pose_prior.h"
#include "tests/default_model_for_tests.h"
#include "tests/solver/solver_scene.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

struct Scores {
  double joint_mm = 0, vertex_mm = 0, min_iou = 1, mean_iou = 0, ms = 0;
};

class PoseSequenceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = test::DefaultBodyModelForTests();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
    const std::vector<PoseVector> poses = test::CmuWalkPoses(*model_, 8, 6);
    if (poses.empty()) GTEST_SKIP() << "shared CMU clip 02_01 absent";
    scene_ = std::make_unique<test::SolverScene>(*model_, poses, 5, 1600, 1200);
    prior_ = ReadPosePrior(std::filesystem::path(D3P_SOURCE_DIR) / "data/pose_prior.json",
                           Skeleton::Default());
    std::vector<simulation::Skeleton18> subject;
    BodyEvaluator evaluator(*model_);
    for (size_t f = 0; f < poses.size(); ++f) {
      evaluator.EvaluateKeypoints(scene_->Truth(f));
      subject.push_back(evaluator.keypoints());
    }
    simulation::DetectionNoiseOptions noise;  // σ 2 px, 10% outliers, 5% missed
    noise.swap_view = 2;
    detections_ = simulation::SimulateDetections(scene_->cameras(), {subject}, noise);
    joints_ = TriangulateSequence(scene_->cameras(), detections_, Joints3dOptions{});
  }

  Scores Solve(bool masks, const PoseSequenceOptions& options) {
    PoseSequenceSolver solver(*model_, &prior_, scene_->cameras(), scene_->shape(), options);
    Scores run;
    int views = 0;
    for (size_t f = 0; f < detections_.size(); ++f) {
      test::CueOptions cues;
      const FrameObservation truth_cues = scene_->Observe(f, cues);
      PoseFrameInput input = SubjectInput(detections_[f], joints_[f], options);
      if (masks) {
        for (size_t v = 0; v < truth_cues.views.size(); ++v)
          input.masks[v] = truth_cues.views[v].mask;
      }
      const SolvedPose r = solver.SolveFrame(input);
      EXPECT_TRUE(r.solved) << "frame " << f << ": " << r.message;
      run.joint_mm +=
          scene_->KeypointError(r.parameters, scene_->Truth(f)) / double(detections_.size());
      run.vertex_mm +=
          scene_->VertexError(r.parameters, scene_->Truth(f)) / double(detections_.size());
      run.ms += 1e3 * r.summary.seconds / double(detections_.size());
      for (double iou : scene_->Iou(r.parameters, {0, 1, 2, 3})) {
        run.min_iou = std::min(run.min_iou, iou);
        run.mean_iou += iou;
        ++views;
      }
    }
    run.mean_iou /= views;
    return run;
  }

  const BodyModel* model_ = nullptr;
  std::unique_ptr<test::SolverScene> scene_;
  PosePrior prior_;
  std::vector<FrameDetections> detections_;
  std::vector<FrameJoints> joints_;
};

TEST_F(PoseSequenceTest, MultiViewSolveMeetsTheAimsAndTheMaskHelps) {
  PoseSequenceOptions options;
  const Scores with_mask = Solve(true, options);
  const Scores joints_only = Solve(false, options);
  std::printf("| cues | keypoints (mm) | vertices (mm) | IoU mean / lowest | ms per frame |\n");
  std::printf("| 2D | %.1f | %.1f | %.3f / %.3f | %.0f |\n", joints_only.joint_mm,
              joints_only.vertex_mm, joints_only.mean_iou, joints_only.min_iou, joints_only.ms);
  std::printf("| 2D + mask | %.1f | %.1f | %.3f / %.3f | %.0f |\n", with_mask.joint_mm,
              with_mask.vertex_mm, with_mask.mean_iou, with_mask.min_iou, with_mask.ms);
  EXPECT_LE(with_mask.joint_mm, 10);
  EXPECT_LE(with_mask.vertex_mm, 15);
  EXPECT_GE(with_mask.min_iou, 0.97);
  EXPECT_LT(with_mask.vertex_mm, 0.5 * joints_only.vertex_mm);
}

// Accuracy against speed of the mask term's vertex subsample (docs/pose_solver.md).
TEST_F(PoseSequenceTest, DenserMaskSamplesCostTimeNotAccuracy) {
  std::printf(
      "| mask samples (voxel) | keypoints (mm) | vertices (mm) | IoU mean / lowest | ms per frame "
      "|\n");
  for (double voxel : {0.03, 0.05, 0.08}) {
    PoseSequenceOptions options;
    options.solver.energy.mask.voxel_m = voxel;
    const Scores s = Solve(true, options);
    std::printf("| %.0f cm | %.1f | %.1f | %.3f / %.3f | %.0f |\n", 100 * voxel, s.joint_mm,
                s.vertex_mm, s.mean_iou, s.min_iou, s.ms);
    EXPECT_LE(s.vertex_mm, 15) << voxel;
  }
}

}  // namespace
}  // namespace d3p
