#pragma once

// How an iterative solver or fit ended, after Ceres' TerminationType. Every
// solver's and fit's result is an `XSummary` with a `termination`, a
// `message` saying why in words, `IsSolutionUsable()` and `BriefReport()`.

#include <string_view>

#include "core/enum_names.h"

namespace d3p {

enum class Termination {
  kConvergence,    // a tolerance was met
  kNoConvergence,  // the iteration or evaluation budget ran out first; the best point found is kept
  kFailure,        // no usable result
};

inline constexpr EnumNames<Termination, 3> kTerminationNames{
    {{{Termination::kConvergence, "CONVERGENCE"},
      {Termination::kNoConvergence, "NO_CONVERGENCE"},
      {Termination::kFailure, "FAILURE"}}}};
// "CONVERGENCE", "NO_CONVERGENCE", "FAILURE".
constexpr std::string_view TerminationName(Termination t) { return kTerminationNames.Name(t); }

// A converged or budget-limited run leaves a usable best point; a failure does not.
constexpr bool IsUsable(Termination t) { return t != Termination::kFailure; }

}  // namespace d3p
