#pragma once

// Bounded particle swarm optimisation with a linearly decreasing inertia
// weight (Shi & Eberhart 1998/1999): each particle keeps its velocity v and
// its best position p; per iteration, for every coordinate,
//   v ← w·v + c1·r1·(p − x) + c2·r2·(g − x),  |v| ≤ v_max,  x ← clamp(x + v),
// with g the swarm's best, r1, r2 uniform in [0, 1) and w going from
// inertia_start to inertia_end over max_iterations. Seeded: the same seed
// gives the same result.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/termination.h"

namespace d3p {

struct PsoOptions {
  int swarm_size = 32;
  int max_iterations = 120;
  double inertia_start = 0.9, inertia_end = 0.4;  // Shi & Eberhart's 0.9 → 0.4
  double cognitive = 2.0, social = 2.0;           // c1, c2
  double max_velocity = 0.5;                      // v_max as a fraction of each coordinate's range
  // Stop early when the best value has improved by less than this (relative)
  // over `stall_iterations` iterations.
  int stall_iterations = 20;
  double stall_tolerance = 1e-4;
  unsigned seed = 1;
  bool Check(std::string* why) const;
};

struct PsoSummary {
  Eigen::VectorXd best;
  double best_value = 0;
  int iterations = 0, evaluations = 0;
  // kConvergence: the swarm stalled (stall_tolerance); kNoConvergence: the
  // iteration limit came first.
  Termination termination = Termination::kNoConvergence;
  std::string message;

  bool IsSolutionUsable() const { return IsUsable(termination) && std::isfinite(best_value); }
  std::string BriefReport() const;  // one line
};

// Minimises `f` over the box [lower, upper]. `starts` are placed in the first
// particles (clamped to the box); the rest start uniformly in the box.
PsoSummary MinimizeWithPso(const std::function<double(const Eigen::VectorXd&)>& f,
                           const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                           const PsoOptions& options,
                           const std::vector<Eigen::VectorXd>& starts = {});

}  // namespace d3p
