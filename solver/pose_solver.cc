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

namespace {

// Levenberg-Marquardt on x as the pose solver runs it. `evaluate(x, h, g,
// costs)` returns E(x), with JᵀJ into *h and Jᵀr into *g;
// `hold(x, d, descent)` says whether unknown d stays where it is this step
// (on a limit that the descent pushes beyond); `project(x)` maps a step's
// result into the feasible set. Returns whether the last evaluation was at
// the result.
// Whether joint-angle DOF `dof` at `value` sits on a limit that the descent
// direction pushes beyond: it is then held for the step (the active set).
bool HeldOnLimit(const Skeleton& skeleton, int dof, double value, double descent) {
  if (dof < kNumRootDofs) return false;
  return (value <= skeleton.lower()[dof] + 1e-12 && descent < 0) ||
         (value >= skeleton.upper()[dof] - 1e-12 && descent > 0);
}

template <class Evaluate, class Hold, class Project>
bool LevenbergMarquardt(const PoseSolverOptions& options, int max_iterations, Eigen::VectorXd* x,
                        const Evaluate& evaluate, const Hold& hold, const Project& project,
                        PoseSolverSummary* summary, TermCosts* costs) {
  const Eigen::Index n = x->size();
  Eigen::MatrixXd h(n, n), trial_h(n, n);
  Eigen::VectorXd g(n), trial_g(n);
  double cost = evaluate(*x, &h, &g, costs);
  summary->evaluations = 1;
  summary->initial_cost = cost;
  double lambda = options.initial_damping;
  TermCosts trial_costs{};
  bool evaluated_at_result = true;
  summary->termination = Termination::kNoConvergence;
  summary->message = "iteration budget spent";
  while (summary->iterations < max_iterations) {
    ++summary->iterations;
    Eigen::MatrixXd damped = h;
    damped.diagonal() += lambda * h.diagonal().cwiseMax(1e-12);
    Eigen::VectorXd rhs = -g;
    // Unknowns held for this step (the active set) leave the others' steps
    // alone, where projecting their steps would bend every other step too.
    for (Eigen::Index d = 0; d < n; ++d) {
      if (!hold(*x, int(d), rhs[d])) continue;
      damped.row(d).setZero();
      damped.col(d).setZero();
      damped(d, d) = 1;
      rhs[d] = 0;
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
    if (predicted < options.function_tolerance * cost) {
      summary->termination = Termination::kConvergence;
      summary->message = "predicted energy decrease below function_tolerance";
      break;
    }
    Eigen::VectorXd trial = *x + step;
    project(&trial);
    const double trial_cost = evaluate(trial, &trial_h, &trial_g, &trial_costs);
    ++summary->evaluations;
    const double actual_step = (trial - *x).norm();
    const double x_norm = x->norm();
    if (std::isfinite(trial_cost) && trial_cost < cost) {
      const double decrease = (cost - trial_cost) / std::max(cost, 1e-300);
      *x = trial;
      cost = trial_cost;
      *costs = trial_costs;
      h.swap(trial_h);
      g.swap(trial_g);
      evaluated_at_result = true;
      lambda = std::max(lambda / 3, options.min_damping);
      if (decrease < options.function_tolerance) {
        summary->termination = Termination::kConvergence;
        summary->message = "energy decrease below function_tolerance";
        break;
      }
    } else {
      evaluated_at_result = false;
      lambda *= 10;
      if (lambda > options.max_damping) {
        summary->termination = Termination::kConvergence;
        summary->message = "no step lowers the energy (a minimum within the damping range)";
        break;
      }
    }
    if (actual_step < options.parameter_tolerance * (x_norm + options.parameter_tolerance)) {
      summary->termination = Termination::kConvergence;
      summary->message = "step below parameter_tolerance";
      break;
    }
  }
  summary->final_cost = cost;
  summary->final_costs = *costs;
  return evaluated_at_result;
}

}  // namespace

void PoseSolver::Minimise(int max_iterations, BodyParameters* parameters,
                          PoseSolverSummary* summary) {
  const Skeleton& skeleton = energy_.evaluator().kinematics().skeleton();
  NormalEquations& normal = *normal_;
  BodyParameters at = *parameters;
  auto evaluate = [&](const Eigen::VectorXd& x, Eigen::MatrixXd* h, Eigen::VectorXd* g,
                      TermCosts* costs) {
    energy_.Unpack(x, &at);
    normal.Reset(energy_.num_unknowns());
    const double cost = energy_.Evaluate(at, &normal, costs);
    *h = normal.Hessian();
    *g = normal.gradient();
    return cost;
  };
  auto hold = [&](const Eigen::VectorXd& x, int d, double descent) {
    return options_.project_onto_limits && d < kNumPoseDofs &&
           HeldOnLimit(skeleton, d, x[d], descent);
  };
  auto project = [&](Eigen::VectorXd* x) {
    if (options_.project_onto_limits)
      x->head<kNumPoseDofs>() = skeleton.Clamp(x->head<kNumPoseDofs>());
  };
  Eigen::VectorXd x = energy_.Pack(*parameters);
  TermCosts costs{};
  const bool at_result =
      LevenbergMarquardt(options_, max_iterations, &x, evaluate, hold, project, summary, &costs);
  energy_.Unpack(x, parameters);
  // The energy's evaluator describes the result (callers read keypoints from it).
  if (!at_result) energy_.Evaluate(*parameters, nullptr, &costs);
}

}  // namespace d3p

namespace d3p {

bool ShapeOverFramesOptions::Check(std::string* why) const {
  if (!(std::isfinite(drop_above_median) && drop_above_median >= 0)) {
    *why =
        "drop_above_median must be finite and non-negative, got " + FormatDouble(drop_above_median);
    return false;
  }
  if (drop_above_median > 0 && drop_above_median < 1) {
    *why = "drop_above_median below 1 would leave out the median frame itself, got " +
           FormatDouble(drop_above_median);
    return false;
  }
  return ShapeAndPoseOptions::Check(why);
}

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

PoseSolverSummary SolveShapeOverFrames(const BodyModel& model, const PosePrior* prior,
                                       const std::vector<FrameObservation>& frames,
                                       std::vector<BodyParameters>* parameters,
                                       const ShapeOverFramesOptions& options,
                                       std::vector<size_t>* kept) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << "shape over frames options: " << why;
  D3P_REQUIRE(!frames.empty() && parameters->size() == frames.size())
      << "shape over frames: " << frames.size() << " frames and " << parameters->size()
      << " starts";
  const auto start = std::chrono::steady_clock::now();
  PoseSolverOptions pose_only = options.solver;
  pose_only.energy.shape = ShapeUnknowns::kFixed;
  PoseSolver first_pose_step(model, prior, pose_only);
  // Later pose steps start from poses that already fit the silhouettes.
  pose_only.joints_first = false;
  PoseSolver pose_step(model, prior, pose_only);
  for (BodyParameters& p : *parameters) {
    p.alpha = parameters->front().alpha;
    p.beta = parameters->front().beta;
  }
  PoseSolverSummary summary;
  int iterations = 0, evaluations = 0;
  auto solve_poses = [&](PoseSolver& step, const std::vector<size_t>& which,
                         std::vector<double>* costs) {
    for (size_t f : which) {
      const PoseSolverSummary s = step.Solve(frames[f], &(*parameters)[f]);
      iterations += s.iterations;
      evaluations += s.evaluations;
      if (costs) costs->push_back(s.final_cost);
      if (!s.IsSolutionUsable()) {
        summary = s;
        summary.message = "pose step of frame " + std::to_string(f) + ": " + s.message;
        return false;
      }
    }
    return true;
  };
  std::vector<size_t> all(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) all[f] = f;
  std::vector<double> pose_costs;
  if (!solve_poses(first_pose_step, all, &pose_costs)) {
    summary.iterations = iterations;
    summary.evaluations = evaluations;
    return summary;
  }
  // A frame whose pose ends far above the others' energy is likely in a
  // local minimum (an arm over the wrong part of a silhouette): the shape
  // would bend to it, so it takes no part.
  std::vector<double> sorted = pose_costs;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  kept->clear();
  for (size_t f = 0; f < frames.size(); ++f) {
    if (options.drop_above_median <= 0 || pose_costs[f] <= options.drop_above_median * median)
      kept->push_back(f);
  }
  const auto num_kept = Eigen::Index(kept->size());
  PoseEnergyOptions shape_energy = options.solver.energy;
  shape_energy.shape = ShapeUnknowns::kFree;
  shape_energy.weights.shape_prior /= double(num_kept);  // once over all frames
  std::vector<std::unique_ptr<PoseEnergy>> energies;
  for (size_t f : *kept) {
    energies.push_back(std::make_unique<PoseEnergy>(model, prior, shape_energy));
    energies.back()->SetFrame(frames[f]);
  }
  constexpr int kShape = kNumBoneScales + kNumShapeOffsets;
  const Eigen::Index shape_at = kNumPoseDofs * num_kept;  // x = [θ of each kept frame | α | β]
  NormalEquations normal;
  BodyParameters at;
  // E over the kept frames; each frame's normal equations land in its pose
  // block, the shared shape block and the two between them.
  auto evaluate = [&](const Eigen::VectorXd& x, Eigen::MatrixXd* h, Eigen::VectorXd* g,
                      TermCosts* costs) {
    h->setZero(x.size(), x.size());
    g->setZero(x.size());
    costs->fill(0);
    double total = 0;
    for (Eigen::Index k = 0; k < num_kept; ++k) {
      at.pose = x.segment<kNumPoseDofs>(kNumPoseDofs * k);
      at.alpha = x.segment<kNumBoneScales>(shape_at);
      at.beta = x.tail<kNumShapeOffsets>();
      normal.Reset(kMaxUnknowns);
      TermCosts frame_costs{};
      total += energies[size_t(k)]->Evaluate(at, &normal, &frame_costs);
      for (size_t t = 0; t < costs->size(); ++t) (*costs)[t] += frame_costs[t];
      const Eigen::MatrixXd& fh = normal.Hessian();
      const Eigen::VectorXd& fg = normal.gradient();
      const Eigen::Index pose_at = kNumPoseDofs * k;
      h->block<kNumPoseDofs, kNumPoseDofs>(pose_at, pose_at) =
          fh.topLeftCorner<kNumPoseDofs, kNumPoseDofs>();
      h->block<kNumPoseDofs, kShape>(pose_at, shape_at) = fh.topRightCorner<kNumPoseDofs, kShape>();
      h->block<kShape, kNumPoseDofs>(shape_at, pose_at) =
          fh.bottomLeftCorner<kShape, kNumPoseDofs>();
      h->block<kShape, kShape>(shape_at, shape_at) += fh.bottomRightCorner<kShape, kShape>();
      g->segment<kNumPoseDofs>(pose_at) = fg.head<kNumPoseDofs>();
      g->segment<kShape>(shape_at) += fg.tail<kShape>();
    }
    return total;
  };
  const Skeleton& skeleton = energies.front()->evaluator().kinematics().skeleton();
  auto hold = [&](const Eigen::VectorXd& x, int d, double descent) {
    return options.solver.project_onto_limits && d < shape_at &&
           HeldOnLimit(skeleton, d % kNumPoseDofs, x[d], descent);
  };
  auto project = [&](Eigen::VectorXd* x) {
    if (!options.solver.project_onto_limits) return;
    for (Eigen::Index k = 0; k < num_kept; ++k)
      x->segment<kNumPoseDofs>(kNumPoseDofs * k) =
          skeleton.Clamp(x->segment<kNumPoseDofs>(kNumPoseDofs * k));
  };
  double initial = -1;
  for (int round = 0; round < options.rounds; ++round) {
    if (round > 0 && !solve_poses(pose_step, *kept, nullptr)) break;
    Eigen::VectorXd x(shape_at + kShape);
    for (Eigen::Index k = 0; k < num_kept; ++k)
      x.segment<kNumPoseDofs>(kNumPoseDofs * k) = (*parameters)[(*kept)[size_t(k)]].pose;
    x.segment<kNumBoneScales>(shape_at) = parameters->front().alpha;
    x.tail<kNumShapeOffsets>() = parameters->front().beta;
    summary = PoseSolverSummary{};
    TermCosts costs{};
    LevenbergMarquardt(options.solver, options.solver.max_iterations, &x, evaluate, hold, project,
                       &summary, &costs);
    if (initial < 0) initial = summary.initial_cost;
    iterations += summary.iterations;
    evaluations += summary.evaluations;
    for (Eigen::Index k = 0; k < num_kept; ++k)
      (*parameters)[(*kept)[size_t(k)]].pose = x.segment<kNumPoseDofs>(kNumPoseDofs * k);
    for (BodyParameters& p : *parameters) {
      p.alpha = x.segment<kNumBoneScales>(shape_at);
      p.beta = x.tail<kNumShapeOffsets>();
    }
    if (!summary.IsSolutionUsable()) break;
  }
  summary.initial_cost = initial;
  summary.iterations = iterations;
  summary.evaluations = evaluations;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace d3p
