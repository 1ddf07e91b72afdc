#pragma once

// The default model's shape space (docs/body_model.md, "α: bone-scale
// groups" and "β: shape directions"):
// α = the skeleton's 8 bone-scale groups, β = 28 smooth, local vertex-offset
// directions built from the rest mesh, its joints and landmarks. Each β
// direction is a windowed scaling or bump: a smooth window (cos⁴
// along a bone or the body's height, times the skinning weight of the region
// it shapes) multiplies a radial, lateral (y), sagittal (x) or uniform
// offset about an axis or centre, or a fixed-direction bump or shift. β = 1
// is 10% of the local radius at the window's peak (bumps and shifts: 2 cm),
// so the directions are comparable.

#include <array>
#include <string>
#include <vector>

#include "body/body_model.h"

namespace d3p {

// Which directions fill the β slots: the shape space's, or the template
// centring's (default_model.cc), which are the same but for one slot. There
// the centring has the neck base's depth, which the template needs to meet
// the population's mean shoulder length, and individuals have the flanks'
// height, which the mean does not need and their iliac crest and tenth rib
// heights do.
enum class ShapeDirections { kShapes, kCentring };

// Names and descriptions of α and β, with their 1σ as far as the tables
// know it: α's are left 0; each β holds its direction's own 1σ in its units,
// 1, or 0.5 for the slab shifts (1 cm) and the neck base's depth.
// SetShapeSigmasFromAnsur (proportioning.h) then sets every α, and each β
// that an ANSUR II column matches, from the survey's spread; the other β
// keep the table's.
std::array<ShapeParameter, kNumBoneScales> AlphaParameterTable();
std::array<ShapeParameter, kNumShapeOffsets> BetaParameterTable(
    ShapeDirections which = ShapeDirections::kShapes);

// Creases sharper than this (dihedral, degrees) in the rest body's torso and
// limbs are relaxed after each bake. The armpit is pinched between the arm
// and the chest's side: a direction's own change (the male chest, a bone
// scaling's blend) sharpens it by 20–25°, so the rest body's is rounded
// below MakeHuman's own 90° to keep every direction within the 100° aim.
inline constexpr double kCreaseRelaxDegrees = 75;
// A direction's own creases at the values the build checks (±3σ; the sex
// at its female and male values), relaxed above this.
inline constexpr double kDirectionCreaseRelaxDegrees = 95;
inline constexpr double kCheckedSigmas = 3;  // each direction checked at ±3σ
// Each direction's creases relaxed out to the shape fit's box (ShapeFitOptions::bound).
inline constexpr double kRelaxedSigmas = 4;

// The sex direction's 1σ and its female and male values for a population
// of `male_share` men: 0 is the mix, a woman −share, a man 1 − share.
void SetSexValues(BodyModel* model, double male_share);

// The β basis for `model`'s rest mesh (uses rest joints, skinning weights,
// the landmarks bust_point, omphalion, buttock_point, crotch,
// left_trochanterion and left/right_acromion, and the flanks' mean height
// ratios of core/ansur.h).
// `sex_field`: the sex direction's offset of every vertex (MakeHuman's male
// body less its female one at his stature, on the template before proportioning: the
// offsets are carried to the proportioned, centred body by vertex); with kCentring it may be
// empty: that direction is zero while the template is centred.
ShapeBasis BuildShapeBasis(const BodyModel& model, const std::vector<Eigen::Vector3d>& sex_field,
                           ShapeDirections which = ShapeDirections::kShapes);

}  // namespace d3p
