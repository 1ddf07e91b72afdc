#pragma once

// Multi-view pose solving of a take, the studio's ground truth: frame by
// frame, the body (its shape fixed, e.g. from the tape measurements) is
// solved to the subject's 2D joints in every view that the cross-validation
// accepted for that joint, and to each view's silhouette, with the pose
// prior, the joint limits and the previous frame (solver/pose_solver.h). A
// track starts, and restarts after a gap, from the triangulated 3D joints
// (FitPoseToJointPositions); otherwise each frame starts from the one before.
// docs/pose_solver.md describes the steps and what was measured.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "body/skeleton_fit.h"
#include "groundtruth/joints3d.h"
#include "iuv_render/label_renderer.h"
#include "solver/pose_solver.h"

namespace d3p {

struct PoseSequenceOptions {
  PoseSolverOptions solver;
  SkeletonFitOptions start;     // the fit to triangulated joints that starts a track
  int min_start_joints = 8;     // triangulated body joints needed to start
  double min_confidence = 0.2;  // detections below are left out
  // Only the views the cross-validation used for a joint (false: every view's
  // detection of the subject, left to the robust loss).
  bool accepted_views_only = true;

  bool Check(std::string* why) const;
};

// One frame's cues for the sequence solver.
struct PoseFrameInput {
  int64_t frame = 0;
  std::vector<std::array<Keypoint2D, kNumKeypoints>> keypoints;  // per view (confidence 0: unused)
  std::vector<const MaskField*> masks;                           // per view, null: none; not owned
  std::array<std::optional<Eigen::Vector3d>, kNumKeypoints> joints;  // triangulated (world, m)
};

// The subject's detections of a frame (the person the triangulation followed
// in each view), keeping a joint's detection only in the views its
// cross-validation used when `accepted_views_only`.
PoseFrameInput SubjectInput(const FrameDetections& detections, const FrameJoints& joints,
                            const PoseSequenceOptions& options);

struct SolvedPose {
  int64_t frame = 0;
  bool solved = false;   // false: no track and too few joints to start one
  bool started = false;  // this frame (re)started the track from the 3D joints
  BodyParameters parameters;
  PoseSolverSummary summary;
  std::vector<double> error_px;        // per view: mean 2D error of the keypoints used (NaN: none)
  std::vector<double> silhouette_iou;  // per view: against the observed mask (NaN: no mask)
  std::string message;                 // why a frame is not solved
};

class PoseSequenceSolver {
 public:
  // Keeps references to `model` and `prior` (null: no pose prior).
  PoseSequenceSolver(const BodyModel& model, const PosePrior* prior, std::vector<Camera> cameras,
                     const BodyParameters& shape, const PoseSequenceOptions& options);

  // Solves the next frame (frames in time order): from the previous frame's
  // result when it is the frame before (which also feeds E_temporal), else from the joints.
  SolvedPose SolveFrame(const PoseFrameInput& input);
  // Starts the pose from 3D joints (root heading from the hips); false when too few.
  bool StartFromJoints(const std::array<std::optional<Eigen::Vector3d>, kNumKeypoints>& joints,
                       BodyParameters* parameters) const;

  // α and β fitted to several frames' cues at once by SolveShapeOverFrames,
  // from this solver's shape in the poses the frames' joints give. Frames
  // without a mask, with too few joints to start, or whose pose fits far
  // worse than the others' are left out (`used` gets the indices of those
  // taken, `summary` the solve's); nullopt when none is
  // left or the solve fails.
  std::optional<BodyParameters> FitShape(const std::vector<PoseFrameInput>& inputs,
                                         std::vector<size_t>* used,
                                         PoseSolverSummary* summary) const;

  const PoseSolver& solver() const { return solver_; }
  // The silhouette of `parameters` in view `v` (CV_8U, 255 on the body).
  cv::Mat RenderMask(const BodyParameters& parameters, size_t v);

 private:
  // The frame's cues as the solver's observation (no previous pose).
  FrameObservation Observation(const PoseFrameInput& input) const;

  const BodyModel& model_;
  const PosePrior* prior_;
  std::vector<Camera> cameras_;
  BodyParameters shape_;
  PoseSequenceOptions options_;
  PoseSolver solver_;
  LabelRenderer renderer_{nullptr};
  BodyEvaluator evaluator_;
  std::optional<SolvedPose> previous_;
};

}  // namespace d3p

namespace d3p {

// The take's bone scales α from its triangulated joints: per bone (upper
// and lower limbs, shoulder and hip widths, trunk sides), the median length
// over the frames where both ends are valid (robust to outlier frames), then
// α fitted to those lengths at rest by Gauss-Newton with a weak pull to the
// mean (α/σ). β stays at the mean. `report` says how many frames each bone had.
BodyParameters EstimateBoneScalesFromJoints(const BodyModel& model,
                                            const std::vector<FrameJoints>& frames,
                                            std::string* report);

}  // namespace d3p
