#pragma once

// The pose solver's energy (docs/pose_solver.md has the equations):
//   E = w_data (w_2d E_2d + w_3d E_3d + w_iuv E_iuv + w_mask (E_mask + E_mask_reverse))
//     + w_prior (w_pose_prior E_pose_prior + w_limit E_limit + w_shape_prior E_shape_prior)
//     + w_temporal E_temporal,
// each term a sum of squared residuals. Image residuals are in units of the
// camera's focal length (pixels / √(fx fy)): the same angular error costs the
// same at any resolution. The mask and IUV terms are averaged over their
// samples and scaled to kReferenceSamples samples per view, so that their
// weights do not change with the subsample or image size.
//
// PoseEnergy evaluates residuals and their analytic Jacobians with respect to
// the unknowns x = [θ (45) | α (8) | β (28)] (shape columns only when the
// shape is free) and hands them to a ResidualSink: the solver's sink builds the
// normal equations, a test's sink keeps the rows.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"
#include "core/enum_names.h"
#include "solver/chart_lookup.h"
#include "solver/observations.h"
#include "solver/pose_prior.h"

namespace d3p {

enum class EnergyTerm {
  kKeypoints2d,
  kMask,         // model vertices outside the observed mask, to the nearest mask pixel
  kMaskReverse,  // observed outline beyond the model's rim, from the nearest rim vertex
  kOrientation,  // E_3d: limb directions
  kIuv,
  kPosePrior,
  kLimits,
  kShapePrior,
  kTemporal,
};
inline constexpr int kNumEnergyTerms = 9;
inline constexpr EnumNames<EnergyTerm, kNumEnergyTerms> kEnergyTermNames{
    {{{EnergyTerm::kKeypoints2d, "2d"},
      {EnergyTerm::kMask, "mask"},
      {EnergyTerm::kMaskReverse, "mask_reverse"},
      {EnergyTerm::kOrientation, "3d"},
      {EnergyTerm::kIuv, "iuv"},
      {EnergyTerm::kPosePrior, "pose_prior"},
      {EnergyTerm::kLimits, "limits"},
      {EnergyTerm::kShapePrior, "shape_prior"},
      {EnergyTerm::kTemporal, "temporal"}}}};
constexpr std::string_view EnergyTermName(EnergyTerm t) { return kEnergyTermNames.Name(t); }

inline constexpr double kReferenceSamples = 1e5;  // mask and IUV terms: their mean × this, per view
inline constexpr int kMaxUnknowns = kNumPoseDofs + kNumBoneScales + kNumShapeOffsets;

// The paper's weights by default.
struct EnergyWeights {
  double data = 1, prior = 1;
  double keypoints_2d = 20, orientation_3d = 300, iuv = 2, mask = 1;
  double mask_reverse = 1;  // not in the paper: the reverse direction of the mask term
  double pose_prior = 0.002, limits = 5;
  double shape_prior = 0.01;  // per (σ units)² of α and β, when the shape is free
  double temporal = 0.003;

  bool Check(std::string* why) const;
  // The weight each term's squared residuals finally carry (outer × inner).
  double Of(EnergyTerm term) const;
};

enum class RobustLoss { kTrivial, kHuber, kCauchy };
inline constexpr EnumNames<RobustLoss, 3> kRobustLossNames{{{{RobustLoss::kTrivial, "trivial"},
                                                             {RobustLoss::kHuber, "huber"},
                                                             {RobustLoss::kCauchy, "cauchy"}}}};

// ρ(s) of a squared residual norm s, as in Ceres: trivial s; Huber s ≤ a²: s,
// else 2a√s − a²; Cauchy a² log(1 + s/a²). The scale a is in focal-length
// units (0.01 is 10 pixels at a focal length of 1000 px).
struct RobustLossOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double scale = 0.01;

  bool Check(std::string* why) const;
  double Rho(double s, double* derivative) const;  // ρ(s) and ρ'(s)
};

enum class MaskVertices {
  kSubsample,  // a fixed, evenly spread subsample of the mesh (one vertex per voxel)
  kAll,        // every vertex (slow; the accuracy reference)
};

struct MaskTermOptions {
  MaskVertices vertices = MaskVertices::kSubsample;
  double voxel_m = 0.05;  // the subsample's spacing on the rest body (hands: a third of it)
  bool reverse = false;   // also pull the model out to observed outline it does not reach
  // A vertex is on the rim in a view when |cos| of its normal to the viewing ray is below this.
  double rim_cosine = 0.3;

  bool Check(std::string* why) const;
};

enum class ShapeUnknowns { kFixed, kFree };

struct PoseEnergyOptions {
  EnergyWeights weights;
  RobustLossOptions keypoint_loss;
  MaskTermOptions mask;
  ShapeUnknowns shape = ShapeUnknowns::kFixed;

  bool Check(std::string* why) const;
};

// Receives residual blocks (1 to 3 rows) already multiplied by √(weight ×
// robust weight), with their Jacobian rows over the unknowns; `cost` is the
// block's contribution to E (weight × ρ).
class ResidualSink {
 public:
  using Rows =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 3, kMaxUnknowns>;
  using Residual = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  virtual ~ResidualSink() = default;
  virtual void Add(EnergyTerm term, double cost, const Residual& residual,
                   const Rows& jacobian) = 0;
};

using TermCosts = std::array<double, kNumEnergyTerms>;

class PoseEnergy {
 public:
  // Keeps references to `model` and `prior` (null: no pose prior), which must outlive it.
  PoseEnergy(const BodyModel& model, const PosePrior* prior, const PoseEnergyOptions& options);

  int num_unknowns() const;
  const PoseEnergyOptions& options() const { return options_; }
  const std::vector<int>& mask_vertices() const { return mask_vertices_; }

  // Prepares a frame: checks the observation (throws d3p::Error naming the
  // view, keypoint or sample at fault) and looks up its IUV samples on the
  // model. The observation must outlive the following Evaluate() calls.
  void SetFrame(const FrameObservation& frame);
  // Evaluates E at `parameters` for the frame set last; with a sink, hands
  // it every residual block and Jacobian. Returns E; `costs` gets E per term.
  double Evaluate(const BodyParameters& parameters, ResidualSink* sink, TermCosts* costs);

  // Whether the dense terms (mask, IUV) take part (the solver's first stage leaves them out).
  void set_dense_terms(bool on) { dense_terms_ = on; }
  // The evaluator at the last Evaluate() (posed keypoints, vertices on request).
  BodyEvaluator& evaluator() { return evaluator_; }
  // The unknowns as a vector, and back.
  Eigen::VectorXd Pack(const BodyParameters& parameters) const;
  void Unpack(const Eigen::VectorXd& x, BodyParameters* parameters) const;

 private:
  struct Context;
  void AddKeypoints(Context& c);
  void AddMask(Context& c);
  void AddOrientations(Context& c);
  void AddIuv(Context& c);
  void AddPriors(Context& c, const BodyParameters& parameters);
  // d point / d unknowns for a vertex or keypoint at the current evaluation.
  void PointJacobian(int vertex, int keypoint, Eigen::Matrix<double, 3, kMaxUnknowns>* j) const;

  const BodyModel& model_;
  const PosePrior* prior_;
  std::vector<Eigen::MatrixXd> prior_maps_;  // per prior part, its constant residual map
  PoseEnergyOptions options_;
  BodyEvaluator evaluator_;
  std::vector<int> mask_vertices_;
  std::vector<Eigen::Vector3d> mask_points_;        // scratch: the mask vertices, posed
  std::vector<Eigen::Vector3d> mask_normals_rest_;  // rest normal of each mask vertex
  std::vector<int> mask_vertex_joint_;              // its most weighted joint
  std::vector<Eigen::Matrix3d> rest_joint_rotations_;
  std::unique_ptr<ChartLookup> charts_;
  const FrameObservation* frame_ = nullptr;
  bool dense_terms_ = true;
  std::vector<std::vector<SurfacePoint>> iuv_points_;    // per view and sample (face −1: none)
  std::vector<std::vector<Eigen::Vector3d>> projected_;  // scratch: per view, pixel + in front
  // Per view, the reverse mask term's dead zone (px): the subsample's spacing
  // seen at the body's depth at the frame's first evaluation.
  std::vector<double> reverse_dead_zone_;
};

}  // namespace d3p
