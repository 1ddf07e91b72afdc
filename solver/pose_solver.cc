#include "solver/pose_solver.h"

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace d3p {
namespace {

// Accumulates JᵀJ and Jᵀr.
class NormalEquations final : public ResidualSink {
 public:
  explicit NormalEquations(int n) : h_(Eigen::MatrixXd::Zero(n, n)), g_(Eigen::VectorXd::Zero(n)) {}
  void Reset() {
    h_.setZero();
    g_.setZero();
  }
  void Add(EnergyTerm, double, const Residual& r, const Rows& j) override {
    h_.selfadjointView<Eigen::Lower>().rankUpdate(j.transpose());
    g_.noalias() += j.transpose() * r;
  }
  Eigen::MatrixXd Hessian() const { return h_.selfadjointView<Eigen::Lower>(); }
  const Eigen::VectorXd& gradient() const { return g_; }

 private:
  Eigen::MatrixXd h_;
  Eigen::VectorXd g_;
};

}  // namespace

bool PoseSolverOptions::Check(std::string* why) const {
  if (!energy.Check(why)) return false;
  if (max_iterations < 0 || max_iterations > 100000) {
    *why = "max_iterations must lie in [0, 100000], got " + std::to_string(max_iterations);
    return false;
  }
  if (!(function_tolerance >= 0 && parameter_tolerance >= 0 && initial_damping > 0 &&
        max_damping > initial_damping)) {
    *why = "tolerances must be non-negative and 0 < initial_damping < max_damping";
    return false;
  }
  return true;
}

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
    : options_(options), energy_(model, prior, options.energy) {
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
  const Skeleton& skeleton = energy_.evaluator().kinematics().skeleton();
  const int n = energy_.num_unknowns();
  NormalEquations normal(n);
  BodyParameters current = *parameters;
  if (options_.project_onto_limits) current.pose = skeleton.Clamp(current.pose);
  TermCosts costs{};
  double cost = energy_.Evaluate(current, &normal, &costs);
  summary.evaluations = 1;
  summary.initial_cost = cost;
  double lambda = options_.initial_damping;
  Eigen::MatrixXd h = normal.Hessian();
  Eigen::VectorXd g = normal.gradient();
  TermCosts trial_costs{};
  summary.termination = Termination::kNoConvergence;
  summary.message = "iteration budget spent";
  while (summary.iterations < options_.max_iterations) {
    ++summary.iterations;
    Eigen::MatrixXd damped = h;
    damped.diagonal() += lambda * h.diagonal().cwiseMax(1e-12);
    const Eigen::VectorXd step = damped.ldlt().solve(-g);
    if (!step.allFinite()) {
      summary.termination = Termination::kFailure;
      summary.message = "the normal equations gave a step that is not finite";
      break;
    }
    const Eigen::VectorXd x = energy_.Pack(current);
    BodyParameters trial = current;
    energy_.Unpack(x + step, &trial);
    if (options_.project_onto_limits) trial.pose = skeleton.Clamp(trial.pose);
    normal.Reset();
    const double trial_cost = energy_.Evaluate(trial, &normal, &trial_costs);
    ++summary.evaluations;
    const double actual_step = (energy_.Pack(trial) - x).norm();
    if (std::isfinite(trial_cost) && trial_cost < cost) {
      const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
      current = trial;
      cost = trial_cost;
      costs = trial_costs;
      h = normal.Hessian();
      g = normal.gradient();
      lambda = std::max(lambda / 3, 1e-12);
      if (decrease < options_.function_tolerance) {
        summary.termination = Termination::kConvergence;
        summary.message = "energy decrease below function_tolerance";
        break;
      }
    } else {
      lambda *= 5;
      if (lambda > options_.max_damping) {
        summary.termination = Termination::kConvergence;
        summary.message = "no step lowers the energy (a minimum within the damping range)";
        break;
      }
    }
    if (actual_step < options_.parameter_tolerance * (x.norm() + options_.parameter_tolerance)) {
      summary.termination = Termination::kConvergence;
      summary.message = "step below parameter_tolerance";
      break;
    }
  }
  // The energy's evaluator must describe the result (callers read keypoints from it).
  if (summary.evaluations > 0) energy_.Evaluate(current, nullptr, &costs);
  *parameters = current;
  summary.final_cost = cost;
  summary.final_costs = costs;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace d3p
