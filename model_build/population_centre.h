#pragma once

// The ANSUR II population's centre on a body model: the shape whose 44 tape
// measurements best match the survey's pooled means (both sexes). The default
// model bakes it in as its rest shape (step 6 of model_build/default_model.h), so that
// α = β = 0 is the mean person in every measurement and the fit's search box
// (±bound σ about zero) is centred on the population rather than on the
// MakeHuman template's proportions.

#include <filesystem>

#include "body/body_evaluator.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/tape_sheet.h"

namespace d3p {

// A wider box than a subject's fit: the template misses some survey means by
// several of the population's σ (docs/body_model.md, "The population centre").
// More particles and iterations than a subject's fit: it runs once per build.
ShapeFitOptions AnsurCentreFitOptions();

// Fits the pooled means of the shared split's two files in `ansur_dir` with
// a standard normal prior; `summary` (optional) gets the fit.
BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir,
                              ShapeFitSummary* summary = nullptr);

}  // namespace d3p
