#include "solver/pose_solver.h"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "solver/normal_equations.h"

namespace d3p {
bool PoseSolverOptions::Check(std::string* why) const {
  if (!energy.Check(why)) return false;
  if (max_iterations < 0 || max_iterations > 100000 || first_stage_iterations < 0 ||
      first_stage_iterations > 100000) {
    *why = "max_iterations and first_stage_iterations must lie in [0, 100000]";
    return false;
  }
  if (!(function_tolerance >= 0 && parameter_tolerance >= 0 && min_damping > 0 &&
        initial_damping >= min_damping && max_damping > initial_damping)) {
    *why = "tolerances must be non-negative and 0 < min_damping <= initial_damping < max_damping";
    return false;
  }
  return true;
}

PoseSolver::~PoseSolver() = default;

std::string PoseSolverSummary::BriefReport() const {
  std::ostringstream s;
  s << "pose solve: " << TerminationName(termination) << " after " << iterations << " iterations ("
    << evaluations << " evaluations, " << seconds * 1e3 << " ms), E " << initial_cost << " -> "
    << final_cost << " [";
  bool first = true;
  for (int t = 0; t < kNumEnergyTerms; ++t) {
    if (final_costs[size_t(t)] == 0) continue;
    s << (first ? "" : ", ") << EnergyTermName(EnergyTerm(t)) << " " << final_costs[size_t(t)];
    first = false;
  }
  s << "]";
  if (!message.empty()) s << ": " << message;
  return s.str();
}

PoseSolver::PoseSolver(const BodyModel& model, const PosePrior* prior,
                       const PoseSolverOptions& options)
    : options_(options),
      energy_(model, prior, options.energy),
      normal_(std::make_unique<NormalEquations>()) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "pose solver options: " << why;
}

PoseSolverSummary PoseSolver::Solve(const FrameObservation& frame, BodyParameters* parameters) {
  const auto start = std::chrono::steady_clock::now();
  PoseSolverSummary summary;
  D3P_REQUIRE(parameters->pose.allFinite() && parameters->alpha.allFinite() &&
              parameters->beta.allFinite())
      << "pose solve: the start has numbers that are not finite";
  energy_.SetFrame(frame);
  bool dense = false;
  for (const ViewObservation& v : frame.views) dense = dense || v.mask || !v.iuv.empty();
  BodyParameters current = *parameters;
  if (options_.project_onto_limits)
    current.pose = energy_.evaluator().kinematics().skeleton().Clamp(current.pose);
  summary.termination = Termination::kNoConvergence;
  summary.message = "iteration budget spent";
  if (dense && options_.joints_first) {
    // The sparse terms first: from a start far from the silhouettes, the
    // dense terms' nearest-point pulls would fight the joints.
    energy_.set_dense_terms(false);
    PoseSolverSummary first;
    Minimise(options_.first_stage_iterations, &current, &first);
    summary.initial_cost = first.initial_cost;
    summary.iterations += first.iterations;
    summary.first_stage_iterations = first.iterations;
    summary.evaluations += first.evaluations;
    energy_.set_dense_terms(true);
    if (!first.IsSolutionUsable()) {
      summary.termination = first.termination;
      summary.message = "first stage: " + first.message;
    }
  }
  if (summary.IsSolutionUsable()) {
    PoseSolverSummary main;
    Minimise(options_.max_iterations, &current, &main);
    if (summary.evaluations == 0) summary.initial_cost = main.initial_cost;
    summary.iterations += main.iterations;
    summary.evaluations += main.evaluations;
    summary.termination = main.termination;
    summary.message = main.message;
    summary.final_cost = main.final_cost;
    summary.final_costs = main.final_costs;
  }
  *parameters = current;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

void PoseSolver::Minimise(int max_iterations, BodyParameters* parameters,
                          PoseSolverSummary* summary) {
  const Skeleton& skeleton = energy_.evaluator().kinematics().skeleton();
  NormalEquations& normal = *normal_;
  normal.Reset(energy_.num_unknowns());
  BodyParameters current = *parameters;
  TermCosts costs{};
  double cost = energy_.Evaluate(current, &normal, &costs);
  summary->evaluations = 1;
  summary->initial_cost = cost;
  double lambda = options_.initial_damping;
  Eigen::MatrixXd h = normal.Hessian();
  Eigen::VectorXd g = normal.gradient();
  TermCosts trial_costs{};
  bool evaluator_at_current = true;
  summary->termination = Termination::kNoConvergence;
  summary->message = "iteration budget spent";
  while (summary->iterations < max_iterations) {
    ++summary->iterations;
    Eigen::MatrixXd damped = h;
    damped.diagonal() += lambda * h.diagonal().cwiseMax(1e-12);
    Eigen::VectorXd rhs = -g;
    if (options_.project_onto_limits) {
      // Angles on a limit that the descent direction pushes beyond it stay
      // there for this step (the active set); projecting their steps instead
      // would bend every other angle's step too.
      for (int d = kNumRootDofs; d < kNumPoseDofs; ++d) {
        const double theta = current.pose[d];
        const bool at_lower = theta <= skeleton.lower()[d] + 1e-12 && rhs[d] < 0;
        const bool at_upper = theta >= skeleton.upper()[d] - 1e-12 && rhs[d] > 0;
        if (!at_lower && !at_upper) continue;
        damped.row(d).setZero();
        damped.col(d).setZero();
        damped(d, d) = 1;
        rhs[d] = 0;
      }
    }
    const Eigen::VectorXd step = damped.ldlt().solve(rhs);
    if (!step.allFinite()) {
      summary->termination = Termination::kFailure;
      summary->message = "the normal equations gave a step that is not finite";
      break;
    }
    // The model's predicted decrease, E(x) − E(x + δ) ≈ −(2 gᵀδ + δᵀHδ): when
    // even that is below the tolerance, the point is a minimum.
    const double predicted = -(2 * g.dot(step) + step.dot(h * step));
    if (predicted < options_.function_tolerance * cost) {
      summary->termination = Termination::kConvergence;
      summary->message = "predicted energy decrease below function_tolerance";
      break;
    }
    const Eigen::VectorXd x = energy_.Pack(current);
    BodyParameters trial = current;
    energy_.Unpack(x + step, &trial);
    if (options_.project_onto_limits) trial.pose = skeleton.Clamp(trial.pose);
    normal.Reset(energy_.num_unknowns());
    const double trial_cost = energy_.Evaluate(trial, &normal, &trial_costs);
    ++summary->evaluations;
    const double actual_step = (energy_.Pack(trial) - x).norm();
    if (std::isfinite(trial_cost) && trial_cost < cost) {
      const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
      current = trial;
      cost = trial_cost;
      costs = trial_costs;
      h = normal.Hessian();
      g = normal.gradient();
      evaluator_at_current = true;
      lambda = std::max(lambda / 3, options_.min_damping);
      if (decrease < options_.function_tolerance) {
        summary->termination = Termination::kConvergence;
        summary->message = "energy decrease below function_tolerance";
        break;
      }
    } else {
      evaluator_at_current = false;
      lambda *= 10;
      if (lambda > options_.max_damping) {
        summary->termination = Termination::kConvergence;
        summary->message = "no step lowers the energy (a minimum within the damping range)";
        break;
      }
    }
    if (actual_step < options_.parameter_tolerance * (x.norm() + options_.parameter_tolerance)) {
      summary->termination = Termination::kConvergence;
      summary->message = "step below parameter_tolerance";
      break;
    }
  }
  // The energy's evaluator describes the result (callers read keypoints from it).
  if (!evaluator_at_current) energy_.Evaluate(current, nullptr, &costs);
  *parameters = current;
  summary->final_cost = cost;
  summary->final_costs = costs;
}

}  // namespace d3p

namespace d3p {

bool ShapeAndPoseOptions::Check(std::string* why) const {
  if (rounds < 1 || rounds > 100) {
    *why = "rounds must lie in [1, 100], got " + std::to_string(rounds);
    return false;
  }
  return solver.Check(why);
}

PoseSolverSummary SolveShapeAndPose(const BodyModel& model, const PosePrior* prior,
                                    const FrameObservation& frame, BodyParameters* parameters,
                                    const ShapeAndPoseOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "shape and pose options: " << why;
  PoseSolverOptions pose_only = options.solver, both = options.solver;
  pose_only.energy.shape = ShapeUnknowns::kFixed;
  both.energy.shape = ShapeUnknowns::kFree;
  both.joints_first = false;  // the pose step before it has fitted the joints
  PoseSolver pose_step(model, prior, pose_only), joint_step(model, prior, both);
  PoseSolverSummary last;
  int iterations = 0, evaluations = 0;
  double seconds = 0, initial = 0;
  for (int round = 0; round < options.rounds; ++round) {
    for (PoseSolver* step : {&pose_step, &joint_step}) {
      last = step->Solve(frame, parameters);
      if (round == 0 && step == &pose_step) initial = last.initial_cost;
      iterations += last.iterations;
      evaluations += last.evaluations;
      seconds += last.seconds;
      if (!last.IsSolutionUsable()) break;
    }
  }
  last.initial_cost = initial;
  last.iterations = iterations;
  last.evaluations = evaluations;
  last.seconds = seconds;
  return last;
}

}  // namespace d3p
