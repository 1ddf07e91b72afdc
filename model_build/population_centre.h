#pragma once

// The ANSUR II population's centre on a body model: the shape whose 44 tape
// measurements best match the survey's pooled means (both sexes). The default
// model bakes it in as its rest shape (step 6 of model_build/default_model.h), so that
// α = β = 0 is the mean person in every measurement and the fit's search box
// (±bound σ about zero) is centred on the population rather than on the
// MakeHuman template's proportions.

#include <filesystem>
#include <map>
#include <string>

#include "body/body_evaluator.h"
#include "shape_from_measurements/shape_fit.h"
#include "shape_from_measurements/tape_sheet.h"

namespace d3p {

// Sets the model's measurement offsets for the measurements whose survey
// reading differs from the mesh's geometry by instrument, posture or
// anatomy the mesh lacks: each the pooled mean of the shared split in
// `ansur_dir` less the model's own value at α = β = 0 (returned as well).
std::map<std::string, double> SetMeasurementOffsets(BodyModel* model,
                                                    const std::filesystem::path& ansur_dir);

// Makes the offsets of those measurements depend on the sex (a slope along
// the model's sex direction): each sex's means of the shared split fitted
// without those measurements in a box of ±bound σ, the sex held at its
// value, the offset is what that sex's mean reading needs beyond the fitted
// body's. Returns the offsets at the female and male values.
std::map<Sex, std::map<std::string, double>> SetSexMeasurementOffsets(
    BodyModel* model, const std::filesystem::path& ansur_dir, double bound);

// More particles and iterations than a subject's fit: it runs once per build.
ShapeFitOptions AnsurCentreFitOptions();

// Fits the pooled means of the shared split's two files in `ansur_dir` with
// a standard normal prior in a box of ±bound σ, the upper back and the sex
// held at zero (the mean is the mix; the upper back's bump, free, pushes
// the shoulder blades flat to trade against the chest); `summary`
// (optional) gets the fit.
BodyParameters FitAnsurCentre(const BodyModel& model, const std::filesystem::path& ansur_dir,
                              double bound, ShapeFitSummary* summary = nullptr);

}  // namespace d3p
