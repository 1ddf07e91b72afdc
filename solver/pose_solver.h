#pragma once

// Solves the body's pose (and, on request, its shape) for one frame by
// Gauss-Newton with Levenberg-Marquardt damping on PoseEnergy's analytic
// Jacobians: the normal equations JᵀJ δ = −Jᵀr are built from the residual
// blocks directly (dense, at most 81 unknowns), a step that raises the energy
// is retried with more damping, and joint angles are kept inside the
// skeleton's limits by projecting every step (the limit term then only
// measures what a start outside them had). Associations (nearest mask pixel,
// rim vertices, active limits) are found anew at every evaluation.
// docs/pose_solver.md has the equations, weights and measured accuracy.

#include <memory>
#include <string>
#include <vector>

#include "core/termination.h"
#include "solver/pose_energy.h"

namespace d3p {

class NormalEquations;

struct PoseSolverOptions {
  PoseEnergyOptions energy;
  // Solve first without the dense terms (mask, IUV) until converged or for at
  // most first_stage_iterations, then with every term for max_iterations.
  bool joints_first = true;
  int first_stage_iterations = 10;
  int max_iterations = 30;
  double function_tolerance = 1e-3;   // stop when a step lowers E by less than this share
  double parameter_tolerance = 1e-8;  // stop when |δ| < this × (|x| + this)
  double initial_damping = 1e-4;      // λ, relative to the normal matrix' diagonal
  double min_damping = 1e-6;          // λ shrinks ×1/3 per accepted step down to this
  double max_damping = 1e10;          // λ grows ×10 per rejected step; give up beyond this
  bool project_onto_limits = true;

  bool Check(std::string* why) const;
};

struct PoseSolverSummary {
  Termination termination = Termination::kNoConvergence;
  std::string message;
  int iterations = 0;              // accepted and rejected steps, both stages
  int first_stage_iterations = 0;  // of them, without the dense terms
  int evaluations = 0;             // energy evaluations (each with Jacobians)
  double initial_cost = 0;         // E at the start
  double final_cost = 0;           // E at the result
  TermCosts final_costs{};         // E per term at the result
  double seconds = 0;

  bool IsSolutionUsable() const { return IsUsable(termination); }
  std::string BriefReport() const;
};

class PoseSolver {
 public:
  // Keeps references to `model` and `prior` (null: no pose prior), which must outlive it.
  PoseSolver(const BodyModel& model, const PosePrior* prior, const PoseSolverOptions& options);
  ~PoseSolver();

  // Solves from `parameters` (the start: e.g. the previous frame's result)
  // and writes the result there; the shape is only changed when free.
  PoseSolverSummary Solve(const FrameObservation& frame, BodyParameters* parameters);

  PoseEnergy& energy() { return energy_; }
  const PoseEnergy& energy() const { return energy_; }
  const PoseSolverOptions& options() const { return options_; }

 private:
  // Levenberg-Marquardt on the energy as configured, from *parameters.
  void Minimise(int max_iterations, BodyParameters* parameters, PoseSolverSummary* summary);

  PoseSolverOptions options_;
  PoseEnergy energy_;
  std::unique_ptr<NormalEquations> normal_;
};

}  // namespace d3p

namespace d3p {

struct ShapeAndPoseOptions {
  PoseSolverOptions solver;  // its energy.shape is set by each step
  int rounds = 3;            // each a pose step (shape fixed) then a joint pose-and-shape step

  bool Check(std::string* why) const;
};

// The first frame's shape from images, as the paper does it: pose and shape
// steps alternate, the shape held to the model's σ by E_shape_prior.
// `parameters` is the start (e.g. the mean shape in a pose from the joints)
// and receives the result. The summary is the last step's, with the
// iterations and time of all.
PoseSolverSummary SolveShapeAndPose(const BodyModel& model, const PosePrior* prior,
                                    const FrameObservation& frame, BodyParameters* parameters,
                                    const ShapeAndPoseOptions& options = {});

struct ShapeOverFramesOptions : ShapeAndPoseOptions {
  // A frame whose first pose step ends above this × the frames' median
  // energy is left out of the shape (0: keep all).
  double drop_above_median = 2;

  bool Check(std::string* why) const;
};

// One shape from several frames of a take (a few well-spread ones: one
// frame's silhouettes leave depth and the hidden side free). Every frame's
// pose is solved with the shape fixed; frames that end far above the
// others' energy are left out (`kept` gets the others); then each round
// solves every kept frame's pose and the shape together (x = [θ_0 … θ_K−1 |
// α | β], dense normal equations) on the sum of their energies, the shape
// prior counted once, and re-solves their poses alone before the next.
// `parameters` holds one start per frame (the shape is taken from the
// first) and receives the poses, each with the fitted shape. The summary is
// the last joint step's, with the iterations and time of all; a pose step
// that fails ends the solve with its termination.
PoseSolverSummary SolveShapeOverFrames(const BodyModel& model, const PosePrior* prior,
                                       const std::vector<FrameObservation>& frames,
                                       std::vector<BodyParameters>* parameters,
                                       const ShapeOverFramesOptions& options,
                                       std::vector<size_t>* kept);

}  // namespace d3p
