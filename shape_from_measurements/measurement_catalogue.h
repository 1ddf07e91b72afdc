#pragma once

// The catalogue of the 44 tape and caliper measurements (in the order of
// docs/measurements.md's definitions table: 14 heights, 13 girths, 9
// lengths, 8 breadths and depths), named after the
// ANSUR II columns, in millimetres: names, kinds, the survey's range and a
// one-line definition each (docs/measurements.md has the long form).

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

inline constexpr int kNumMeasurements = 44;
using MeasurementVector = std::array<double, kNumMeasurements>;  // millimetres

enum class MeasurementType { kHeight, kGirth, kLength, kBreadth };

struct MeasurementInfo {
  const char* name;  // ANSUR II column
  MeasurementType type;
  // The smallest and largest value among the 4,045 subjects of the shared
  // ANSUR II split (mm): input outside [0.75·min, 1.25·max] is rejected.
  double ansur_min, ansur_max;
  const char* definition;  // on the model, one line (docs/measurements.md has the long form)
};

// In catalogue order: 14 heights, 13 girths, 9 lengths, 8 breadths and depths.
const std::array<MeasurementInfo, kNumMeasurements>& Measurements();
int FindMeasurement(std::string_view name);  // −1 when unknown
std::string MeasurementNameList();           // "stature, acromialheight, …"

// What a measurement draws on the body, for pictures: a closed tape loop, an
// open tape path, or the two points of a caliper or height rod.
struct MeasurementGeometry {
  enum Kind { kLoop, kPath, kCaliper } kind = kPath;
  std::vector<Eigen::Vector3d> points;
};

// The catalogue's entries, for compile-time lookups (MeasurementIndex).
inline constexpr std::array<MeasurementInfo, kNumMeasurements> kMeasurementCatalogue = {{
    {"stature", MeasurementType::kHeight, 1409, 1980, "top of the head (vertex) above the floor"},
    {"acromialheight", MeasurementType::kHeight, 1115, 1654,
     "acromion (top outer edge of the shoulder)"},
    {"axillaheight", MeasurementType::kHeight, 1038, 1531,
     "axilla: the posterior point of the trunk/upper-arm seam at the population's mean height "
     "ratio"},
    {"cervicaleheight", MeasurementType::kHeight, 1184, 1718,
     "cervicale (C7): back midline at the population's mean height ratio"},
    {"chestheight", MeasurementType::kHeight, 984, 1496, "bust point"},
    {"crotchheight", MeasurementType::kHeight, 610, 1031,
     "crotch (lowest midline point of the trunk)"},
    {"iliocristaleheight", MeasurementType::kHeight, 816, 1253,
     "iliocristale: most lateral point of the flank at the population's mean height ratio"},
    {"kneeheightmidpatella", MeasurementType::kHeight, 346, 612,
     "mid-patella (front of the knee at the knee joint)"},
    {"lateralmalleolusheight", MeasurementType::kHeight, 43, 93,
     "lateral malleolus (outer ankle bone at the ankle joint)"},
    {"suprasternaleheight", MeasurementType::kHeight, 1131, 1640,
     "suprasternale: front midline at the population's mean height ratio"},
    {"tenthribheight", MeasurementType::kHeight, 868, 1305,
     "tenth rib: most lateral point of the flank at the population's mean height ratio"},
    {"trochanterionheight", MeasurementType::kHeight, 660, 1090,
     "trochanterion: most lateral point of the hip at the population's mean height ratio"},
    {"waistheightomphalion", MeasurementType::kHeight, 805, 1245, "omphalion (navel)"},
    {"wristheight", MeasurementType::kHeight, 672, 1009,
     "stylion with the arm hanging straight down: acromion height less acromion-radiale-stylion"},
    {"headcircumference", MeasurementType::kGirth, 500, 635,
     "head, horizontal, 2 cm above the eyes"},
    {"neckcircumference", MeasurementType::kGirth, 280, 514,
     "neck, perpendicular to its axis, 35% of the way from the neck base (front) to nose height; "
     "the section's curves round the neck"},
    {"neckcircumferencebase", MeasurementType::kGirth, 321, 545,
     "neck base: the plane through the template's neck-base ring at back and front midline; the "
     "section's curves round the neck"},
    {"shouldercircumference", MeasurementType::kGirth, 858, 1413,
     "trunk and upper arms, horizontal, 5 cm below the acromion"},
    {"chestcircumference", MeasurementType::kGirth, 726, 1469,
     "trunk, horizontal, at the bust point"},
    {"waistcircumference", MeasurementType::kGirth, 611, 1379,
     "trunk, horizontal, at the omphalion"},
    {"buttockcircumference", MeasurementType::kGirth, 737, 1341,
     "trunk and thighs, horizontal, at the buttock point"},
    {"thighcircumference", MeasurementType::kGirth, 412, 868,
     "left thigh, horizontal, 2 cm below the crotch"},
    {"lowerthighcircumference", MeasurementType::kGirth, 290, 600,
     "left thigh, horizontal, 8 cm above mid-patella"},
    {"calfcircumference", MeasurementType::kGirth, 266, 523,
     "left calf, horizontal, at the level of its largest girth at rest"},
    {"anklecircumference", MeasurementType::kGirth, 156, 293,
     "left ankle, horizontal, at the level of its smallest girth above the malleolus at rest"},
    {"wristcircumference", MeasurementType::kGirth, 134, 212,
     "left wrist, perpendicular to the forearm, at the stylion"},
    {"verticaltrunkcircumferenceusa", MeasurementType::kGirth, 1342, 1966,
     "trunk, in the plane through mid-shoulder and crotch that holds the front-back axis"},
    {"acromionradialelength", MeasurementType::kLength, 249, 393, "acromion to radiale, straight"},
    {"radialestylionlength", MeasurementType::kLength, 169, 328, "radiale to stylion, straight"},
    {"shoulderelbowlength", MeasurementType::kLength, 271, 423,
     "acromion to the olecranon tip along the upper arm, elbow flexed 90°"},
    {"shoulderlength", MeasurementType::kLength, 108, 185,
     "side of the neck base to acromion, over the skin"},
    {"sleevelengthspinewrist", MeasurementType::kLength, 636, 1043,
     "cervicale to acromion over the skin, to the olecranon tip, to the stylion with the elbow "
     "fully flexed (150°)"},
    {"sleeveoutseam", MeasurementType::kLength, 410, 709,
     "acromion to radiale to stylion, straight segments"},
    {"waistbacklength", MeasurementType::kLength, 345, 598,
     "cervicale down the back midline to the omphalion level, a taut tape"},
    {"crotchlengthomphalion", MeasurementType::kLength, 473, 799,
     "omphalion through the crotch to the back at omphalion level, a taut tape"},
    {"crotchlengthposterioromphalion", MeasurementType::kLength, 247, 468,
     "crotch to the back at omphalion level, a taut tape"},
    {"biacromialbreadth", MeasurementType::kBreadth, 283, 484, "acromion to acromion, straight"},
    {"bideltoidbreadth", MeasurementType::kBreadth, 358, 637,
     "side-to-side extent of the shoulder girth's section"},
    {"chestbreadth", MeasurementType::kBreadth, 213, 363,
     "side-to-side extent of the chest section"},
    {"chestdepth", MeasurementType::kBreadth, 171, 383,
     "front-to-back extent of the chest section"},
    {"hipbreadth", MeasurementType::kBreadth, 264, 473,
     "side-to-side extent of the trunk and thighs at the trochanterion"},
    {"waistbreadth", MeasurementType::kBreadth, 211, 459,
     "side-to-side extent of the waist section"},
    {"waistdepth", MeasurementType::kBreadth, 145, 406,
     "front-to-back extent of the waist section"},
    {"buttockdepth", MeasurementType::kBreadth, 171, 349,
     "front-to-back extent of the buttock section"},
}};

// A measurement's index by name, at compile time.
consteval int MeasurementIndex(std::string_view name) {
  for (int i = 0; i < kNumMeasurements; ++i) {
    if (name == kMeasurementCatalogue[i].name) return i;
  }
  throw "unknown measurement";
}

}  // namespace d3p
