#pragma once

// Many subjects fitted on worker threads (each with its own measurement
// function; the model, measurer and prior are shared read-only), and the
// two population products made from them: the learned shape prior and the
// accuracy tables against ANSUR II.

#include <functional>
#include <string>
#include <vector>

#include "shape_from_measurements/shape_fit.h"

namespace d3p {

struct SubjectFit {
  std::string id;
  ShapeFitSummary fit;
};

// Fits each sheet with options.seed + its index as seed (so a subject's fit
// does not depend on the thread count); `progress` is called once per
// finished subject from the worker threads (serialised).
std::vector<SubjectFit> FitSubjects(const BodyModel& model, const BodyMeasurer& measurer,
                                    const std::vector<std::pair<std::string, TapeSheet>>& subjects,
                                    const ShapePrior& prior, const ShapeFitOptions& options,
                                    int threads, const std::function<void()>& progress = {});

// Markdown: per measurement, mean and 95th-percentile absolute residual (mm)
// by sex and pooled; the distribution of the per-subject mean absolute
// residual (percentiles); how it was made.
std::string AccuracyReport(const std::vector<SubjectFit>& men, const std::vector<SubjectFit>& women,
                           const std::string& how);

}  // namespace d3p
