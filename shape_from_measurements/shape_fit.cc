#include "shape_from_measurements/shape_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlopt.hpp>

#include "core/enum_names.h"
#include "core/error.h"
#include "shape_from_measurements/shape_function.h"

namespace d3p {
namespace {

constexpr int kDims = kNumBoneScales + kNumShapeOffsets;

struct Objective {
  ShapeMeasurementFunction* f;
  const BodyModel* model;
  const TapeSheet* targets;
  const ShapePrior* prior;
  const ShapeFitOptions* options;
  int evaluations = 0;
  double best = INFINITY;
  Eigen::VectorXd best_z;
  MeasurementVector last{};     // the measurements of the last evaluation
  std::map<int, double> fixed;  // coordinates held at a value, whatever the search gives
  Eigen::VectorXd held;         // the searched point with them held (reused)

  double operator()(const Eigen::VectorXd& searched) {
    const Eigen::VectorXd& z = Held(searched);
    const MeasurementVector m = (*f)(ShapeFromStandardised(*model, z));
    last = m;
    double sum = 0;
    for (int i = 0; i < kNumMeasurements; ++i) {
      if (targets->mm[i]) sum += std::abs(m[i] - *targets->mm[i]);
    }
    const double e = options->measurement_weight * sum + options->prior_weight * prior->Energy(z);
    ++evaluations;
    if (e < best) {
      best = e;
      best_z = z;
    }
    return e;
  }
  const Eigen::VectorXd& Held(const Eigen::VectorXd& searched) {
    if (fixed.empty()) return searched;
    held = searched;
    for (const auto& [k, value] : fixed) held[k] = value;
    return held;
  }
};

double NloptObjective(unsigned n, const double* x, double* gradient, void* data) {
  D3P_CHECK(gradient == nullptr) << "derivative-free methods only";
  return (*static_cast<Objective*>(data))(Eigen::Map<const Eigen::VectorXd>(x, n));
}

// How one stage of the fit ended.
struct StageEnd {
  Termination termination;
  std::string message;
};

// Runs an NLopt algorithm from `start`; the objective keeps the best point
// seen, so a method that stops on round-off or its budget still counts.
StageEnd RunNlopt(nlopt::algorithm algorithm, Objective* objective, const Eigen::VectorXd& start,
                  double bound, int max_evaluations, double relative_tolerance, unsigned seed) {
  nlopt::srand(seed);
  nlopt::opt opt(algorithm, kDims);
  opt.set_lower_bounds(std::vector<double>(kDims, -bound));
  opt.set_upper_bounds(std::vector<double>(kDims, bound));
  opt.set_min_objective(NloptObjective, objective);
  opt.set_maxeval(max_evaluations);
  if (relative_tolerance > 0) opt.set_ftol_rel(relative_tolerance);
  if (algorithm == nlopt::GN_MLSL_LDS) {
    nlopt::opt local(nlopt::LN_BOBYQA, kDims);
    local.set_ftol_rel(1e-5);
    local.set_maxeval(std::max(50, max_evaluations / 20));
    opt.set_local_optimizer(local);
  }
  if (algorithm == nlopt::LN_BOBYQA) opt.set_initial_step(std::vector<double>(kDims, 0.25));
  std::vector<double> x(start.data(), start.data() + kDims);
  for (double& v : x) v = std::clamp(v, -bound, bound);
  double value = 0;
  try {
    const nlopt::result r = opt.optimize(x, value);
    switch (r) {
      case nlopt::MAXEVAL_REACHED:
        return {Termination::kNoConvergence, "evaluation limit"};
      case nlopt::FTOL_REACHED:
        return {Termination::kConvergence, "relative change of E below tolerance"};
      case nlopt::XTOL_REACHED:
        return {Termination::kConvergence, "step below tolerance"};
      default:
        return {Termination::kConvergence, "nlopt result " + std::to_string(static_cast<int>(r))};
    }
  } catch (const nlopt::roundoff_limited&) {
    return {Termination::kConvergence, "round-off limited (best point kept)"};
  } catch (const std::runtime_error& e) {
    return {Termination::kFailure, std::string("nlopt stopped: ") + e.what()};
  }
}

// Levenberg–Marquardt (Ceres) on the same energy made smooth: each residual
// through a soft-L1 loss (≈ |r| beyond 1 mm, quadratic inside), the prior as
// the Mahalanobis residual of the mixture component most responsible for the
// start. Numeric derivatives (the measurement functions have no analytic
// Jacobian yet). Returns Ceres's one-line report.
StageEnd RunLevenbergMarquardt(Objective* objective, const ShapeFitOptions& options,
                               int max_iterations) {
  const ShapePrior& prior = *objective->prior;
  const Eigen::VectorXd start = objective->best_z;
  const int component = prior.MostResponsibleComponent(start);
  const Eigen::MatrixXd& inverse_factor = prior.inverse_factor(component);
  const Eigen::VectorXd& prior_mean = prior.means()[component];
  std::vector<int> given;
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (objective->targets->mm[i]) given.push_back(i);
  }
  struct Residuals {
    Objective* objective;
    const std::vector<int>* given;
    bool operator()(double const* const* parameters, double* residuals) const {
      const Eigen::Map<const Eigen::VectorXd> z(parameters[0], kDims);
      (*objective)(z);  // keeps the best point by E
      const MeasurementVector m = objective->last;
      for (size_t k = 0; k < given->size(); ++k)
        residuals[k] = m[(*given)[k]] - *objective->targets->mm[(*given)[k]];
      return true;
    }
  };
  struct PriorResidual {
    Eigen::MatrixXd inverse_factor;
    Eigen::VectorXd mean;
    double weight;
    const std::map<int, double>* fixed;
    bool operator()(double const* const* parameters, double* residuals) const {
      Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(parameters[0], kDims);
      for (const auto& [k, value] : *fixed) z[k] = value;
      Eigen::Map<Eigen::VectorXd>(residuals, kDims) =
          std::sqrt(weight) * inverse_factor * (z - mean);
      return true;
    }
  };
  std::vector<double> z(start.data(), start.data() + kDims);
  ceres::Problem problem;
  ceres::NumericDiffOptions diff;
  diff.relative_step_size = 1e-4;
  auto* measurements = new ceres::DynamicNumericDiffCostFunction<Residuals, ceres::FORWARD>(
      new Residuals{objective, &given}, ceres::TAKE_OWNERSHIP, diff);
  measurements->AddParameterBlock(kDims);
  measurements->SetNumResiduals(static_cast<int>(given.size()));
  problem.AddResidualBlock(measurements,
                           new ceres::ScaledLoss(new ceres::SoftLOneLoss(1.0),
                                                 options.measurement_weight, ceres::TAKE_OWNERSHIP),
                           z.data());
  auto* prior_cost = new ceres::DynamicNumericDiffCostFunction<PriorResidual, ceres::FORWARD>(
      new PriorResidual{inverse_factor, prior_mean, options.prior_weight, &objective->fixed},
      ceres::TAKE_OWNERSHIP, diff);
  prior_cost->AddParameterBlock(kDims);
  prior_cost->SetNumResiduals(kDims);
  problem.AddResidualBlock(prior_cost, nullptr, z.data());
  for (int i = 0; i < kDims; ++i) {
    problem.SetParameterLowerBound(z.data(), i, -options.bound);
    problem.SetParameterUpperBound(z.data(), i, options.bound);
  }
  if (!objective->fixed.empty()) {
    std::vector<int> held;
    for (const auto& [k, value] : objective->fixed) held.push_back(k);
    problem.SetManifold(z.data(), new ceres::SubsetManifold(kDims, held));
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = max_iterations;
  solver.function_tolerance = 1e-9;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  const Termination t = summary.termination_type == ceres::CONVERGENCE ? Termination::kConvergence
                        : summary.termination_type == ceres::NO_CONVERGENCE
                            ? Termination::kNoConvergence
                            : Termination::kFailure;
  return {t, std::string(ceres::TerminationTypeToString(summary.termination_type)) + " after " +
                 std::to_string(summary.iterations.size()) + " iterations"};
}

}  // namespace

namespace {
constexpr EnumNames<ShapeFitMethod, 5> kShapeFitMethodNames{{{{ShapeFitMethod::kPso, "pso"},
                                                              {ShapeFitMethod::kCrs2, "crs2"},
                                                              {ShapeFitMethod::kEsch, "esch"},
                                                              {ShapeFitMethod::kIsres, "isres"},
                                                              {ShapeFitMethod::kMlsl, "mlsl"}}}};
}  // namespace

const char* ShapeFitMethodName(ShapeFitMethod m) { return kShapeFitMethodNames.Name(m).data(); }

ShapeFitMethod ParseShapeFitMethod(const std::string& name) {
  if (const auto m = kShapeFitMethodNames.Parse(name)) return *m;
  ThrowInputError("--method", "", "unknown method (" + kShapeFitMethodNames.List() + ")", name);
}

bool ShapeFitOptions::Check(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(measurement_weight > 0) || !(prior_weight >= 0)) return fail("weights: w1 > 0, w2 >= 0");
  if (!(bound > 0 && bound <= 10)) return fail("bound must be in (0, 10] standard deviations");
  if (global_evaluations < 10 || local_evaluations < 10)
    return fail("evaluation budgets must be at least 10");
  for (const auto& [k, value] : fixed) {
    if (k < 0 || k >= kDims) return fail("fixed coordinate index out of range");
    if (!(std::abs(value) <= bound)) return fail("fixed coordinate outside the box");
  }
  return pso.Check(why);
}

BodyParameters ShapeFromStandardised(const BodyModel& model, const Eigen::VectorXd& z) {
  BodyParameters p;
  for (int i = 0; i < kNumBoneScales; ++i) p.alpha[i] = z[i] * model.alpha[i].sigma;
  for (int i = 0; i < kNumShapeOffsets; ++i)
    p.beta[i] = z[kNumBoneScales + i] * model.beta[i].sigma;
  return p;
}

Eigen::VectorXd StandardisedFromShape(const BodyModel& model, const BodyParameters& shape) {
  Eigen::VectorXd z(kDims);
  for (int i = 0; i < kNumBoneScales; ++i) z[i] = shape.alpha[i] / model.alpha[i].sigma;
  for (int i = 0; i < kNumShapeOffsets; ++i)
    z[kNumBoneScales + i] = shape.beta[i] / model.beta[i].sigma;
  return z;
}

std::map<int, double> FixedCoordinates(const BodyModel& model, const TapeSheet& sheet,
                                       const ShapeFitOptions& options) {
  std::map<int, double> fixed = options.fixed;
  const int k = model.SexDirection();
  // A model without a sex direction: the sheet's sex changes nothing.
  if (!options.use_sheet_sex || !sheet.sex || k < 0) return fixed;
  const ShapeParameter& p = model.beta[k];
  const double value = (*sheet.sex == Sex::kFemale ? p.female : p.male) / p.sigma;
  fixed[kNumBoneScales + k] = std::clamp(value, -options.bound, options.bound);
  return fixed;
}

ShapeFitSummary FitShape(const BodyModel& model, const BodyMeasurer& measurer,
                         const TapeSheet& targets, const ShapePrior& prior,
                         const ShapeFitOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw Error("shape fit options: " + why);
  if (targets.count() == 0) ThrowInputError(targets.source, "measurements", "no measurement given");
  D3P_REQUIRE(prior.dimensions() == kDims)
      << "shape prior of " << prior.dimensions() << " dimensions; the model has " << kDims;
  for (const auto& a : model.alpha)
    D3P_REQUIRE(a.sigma > 0) << "model parameter " << a.name << " has no sigma";
  for (const auto& b : model.beta)
    D3P_REQUIRE(b.sigma > 0) << "model parameter " << b.name << " has no sigma";
  const auto start = std::chrono::steady_clock::now();
  ShapeMeasurementFunction f(model, measurer);
  Objective objective{&f,       &model,
                      &targets, &prior,
                      &options, 0,
                      INFINITY, Eigen::VectorXd::Zero(kDims),
                      {},       FixedCoordinates(model, targets, options),
                      {}};
  ShapeFitSummary report;
  report.targets = targets;
  report.method = ShapeFitMethodName(options.method);
  report.seed = options.seed;
  const Eigen::VectorXd mean = Eigen::VectorXd::Zero(kDims);
  if (options.method == ShapeFitMethod::kPso) {
    PsoOptions pso = options.pso;
    pso.seed = options.seed;
    // The prior's component means start the swarm, the rest is uniform in the box.
    const PsoSummary s =
        MinimizeWithPso([&](const Eigen::VectorXd& z) { return objective(z); },
                        Eigen::VectorXd::Constant(kDims, -options.bound),
                        Eigen::VectorXd::Constant(kDims, options.bound), pso, prior.means());
    report.termination = s.termination;
    report.message = "PSO: " + s.message + " after " + std::to_string(s.iterations) + " iterations";
  } else {
    const nlopt::algorithm a = options.method == ShapeFitMethod::kCrs2    ? nlopt::GN_CRS2_LM
                               : options.method == ShapeFitMethod::kEsch  ? nlopt::GN_ESCH
                               : options.method == ShapeFitMethod::kIsres ? nlopt::GN_ISRES
                                                                          : nlopt::GN_MLSL_LDS;
    const StageEnd end =
        RunNlopt(a, &objective, mean, options.bound, options.global_evaluations, 0.0, options.seed);
    report.termination = end.termination;
    report.message = std::string(report.method) + ": " + end.message;
  }
  report.global_evaluations = objective.evaluations;
  if (options.refine) {
    // Derivative-free quadratic models stall on the kinks of Σ|r| in 34
    // dimensions: Levenberg–Marquardt on the smoothed energy first, then
    // BOBYQA polishes E itself from the best point.
    // The fit ends as its last stage does (a failed middle stage leaves the best point so far).
    if (options.levenberg_marquardt_iterations > 0) {
      report.message += "; LM: " + RunLevenbergMarquardt(&objective, options,
                                                         options.levenberg_marquardt_iterations)
                                       .message;
    }
    const StageEnd end =
        RunNlopt(nlopt::LN_BOBYQA, &objective, objective.best_z, options.bound,
                 options.local_evaluations, options.local_relative_tolerance, options.seed);
    report.termination = end.termination;
    report.message += "; BOBYQA: " + end.message;
  }
  report.local_evaluations = objective.evaluations - report.global_evaluations;
  for (const auto& [k, value] : objective.fixed) objective.best_z[k] = value;
  report.shape = ShapeFromStandardised(model, objective.best_z);
  report.fitted = f(report.shape);
  report.energy = objective.best;
  report.prior_energy = prior.Energy(objective.best_z);
  int n = 0;
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (!targets.mm[i]) continue;
    const double r = std::abs(report.fitted[i] - *targets.mm[i]);
    report.mean_abs_residual_mm += r;
    report.max_abs_residual_mm = std::max(report.max_abs_residual_mm, r);
    ++n;
  }
  report.mean_abs_residual_mm /= n;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // A refinement stage that failed leaves the best point the earlier stages
  // found: the fit did not converge, but its result stands.
  if (options.refine && report.termination == Termination::kFailure)
    report.termination = Termination::kNoConvergence;
  if (!std::isfinite(report.energy)) report.termination = Termination::kFailure;
  return report;
}

std::string ShapeFitSummary::BriefReport() const {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << TerminationName(termination) << ": mean |residual| "
      << mean_abs_residual_mm << " mm, largest " << max_abs_residual_mm << " mm; E = " << energy
      << " (prior " << prior_energy << "); " << global_evaluations << " + " << local_evaluations
      << " evaluations in " << seconds << " s (" << message << ")";
  return out.str();
}

}  // namespace d3p
