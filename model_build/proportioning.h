#pragma once

// The eight measurements the default model is first proportioned on
// (millimetres, ANSUR II column names), before the shape fit to all 44
// centres it (model_build/default_model.h). Heights are from the floor (the
// lowest vertex); girths are convex perimeters of a horizontal section of the
// trunk and legs.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "body/body_model.h"

namespace d3p {

// Charts of the torso, legs and head (everything but arms and hands), per triangle.
std::vector<bool> TrunkAndLegTriangles(const BodyModel& model);

// The proportioning measurements (millimetres, ANSUR II column names) of
// posed vertices of `model` (rest pose): stature, crotchheight,
// acromialheight, biacromialbreadth, sleeveoutseam, chestcircumference,
// waistcircumference, buttockcircumference. Uses the landmarks
// crotch, left/right_acromion, left_radiale, left_stylion, bust_point,
// omphalion, buttock_point.
std::map<std::string, double> ProportionMeasurements(const BodyModel& model,
                                                     const std::vector<Eigen::Vector3d>& vertices);

// Their ANSUR II column names.
const std::vector<std::string>& ProportionColumns();

// 1σ of each α and β from the ANSUR II spread of a matching measurement: CV,
// half the 16th–84th percentile range within each sex, averaged over the
// sexes, relative to the pooled mean. α₀ (overall) is stature's CV; each
// other α group's is what its length varies beyond the overall scale,
// √(CV² − CV_stature²), at least 0.02. A matched β is CV / 0.1 (β = 1 is 10%
// of the local radius); β directions without a matching survey column keep
// the σ their table gives (shape_space.h).
void SetShapeSigmasFromAnsur(BodyModel* model, const std::filesystem::path& male_csv,
                             const std::filesystem::path& female_csv);

}  // namespace d3p
