#include "shape_from_measurements/pso.h"

#include <cmath>
#include <random>

#include "core/error.h"

namespace d3p {

bool PsoOptions::Check(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (swarm_size < 2) return fail("PSO needs at least 2 particles");
  if (max_iterations < 1) return fail("PSO needs at least 1 iteration");
  if (!(inertia_start >= 0 && inertia_end >= 0 && inertia_start < 1.5 && inertia_end < 1.5))
    return fail("PSO inertia must be in [0, 1.5)");
  if (!(cognitive >= 0 && social >= 0))
    return fail("PSO acceleration constants must be non-negative");
  if (!(max_velocity > 0 && max_velocity <= 1)) return fail("PSO max_velocity must be in (0, 1]");
  if (stall_iterations < 1 || !(stall_tolerance >= 0))
    return fail("PSO stall rule must be positive");
  return true;
}

PsoSummary MinimizeWithPso(const std::function<double(const Eigen::VectorXd&)>& f,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           const PsoOptions& options, const std::vector<Eigen::VectorXd>& starts) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  const int n = static_cast<int>(lower.size());
  D3P_REQUIRE(upper.size() == n && (upper.array() > lower.array()).all())
      << "PSO needs lower < upper in every coordinate";
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::VectorXd range = upper - lower, v_max = options.max_velocity * range;
  const int m = options.swarm_size;
  std::vector<Eigen::VectorXd> x(m), v(m), best(m);
  std::vector<double> best_value(m);
  PsoSummary summary;
  summary.best_value = INFINITY;
  for (int i = 0; i < m; ++i) {
    x[i].resize(n);
    v[i].resize(n);
    for (int k = 0; k < n; ++k) {
      x[i][k] = lower[k] + unit(rng) * range[k];
      v[i][k] = (2 * unit(rng) - 1) * v_max[k];
    }
    if (i < static_cast<int>(starts.size())) x[i] = starts[i].cwiseMax(lower).cwiseMin(upper);
    best[i] = x[i];
    best_value[i] = f(x[i]);
    ++summary.evaluations;
    if (best_value[i] < summary.best_value) {
      summary.best_value = best_value[i];
      summary.best = x[i];
    }
  }
  double value_at_stall_check = summary.best_value;
  int last_check = 0;
  summary.termination = Termination::kNoConvergence;
  summary.message = "iteration limit";
  for (int it = 1; it <= options.max_iterations; ++it) {
    const double w = options.inertia_start + (options.inertia_end - options.inertia_start) *
                                                 (it - 1) / std::max(1, options.max_iterations - 1);
    for (int i = 0; i < m; ++i) {
      for (int k = 0; k < n; ++k) {
        const double vk = w * v[i][k] + options.cognitive * unit(rng) * (best[i][k] - x[i][k]) +
                          options.social * unit(rng) * (summary.best[k] - x[i][k]);
        v[i][k] = std::clamp(vk, -v_max[k], v_max[k]);
        x[i][k] = std::clamp(x[i][k] + v[i][k], lower[k], upper[k]);
      }
      const double value = f(x[i]);
      ++summary.evaluations;
      if (value < best_value[i]) {
        best_value[i] = value;
        best[i] = x[i];
        if (value < summary.best_value) {
          summary.best_value = value;
          summary.best = x[i];
        }
      }
    }
    summary.iterations = it;
    if (it - last_check >= options.stall_iterations) {
      if (value_at_stall_check - summary.best_value <=
          options.stall_tolerance * std::abs(value_at_stall_check)) {
        summary.termination = Termination::kConvergence;
        summary.message = "stalled: best improved by less than " +
                          std::to_string(options.stall_tolerance) + " (relative) in " +
                          std::to_string(options.stall_iterations) + " iterations";
        break;
      }
      value_at_stall_check = summary.best_value;
      last_check = it;
    }
  }
  return summary;
}

std::string PsoSummary::BriefReport() const {
  return "PSO: " + std::string(TerminationName(termination)) + " (" + message + ") after " +
         std::to_string(iterations) + " iterations, " + std::to_string(evaluations) +
         " evaluations, best " + FormatDouble(best_value);
}

}  // namespace d3p
