#pragma once

// The landmarks the 44 measurements are taken at, found once on the rest
// mesh: those the model names (acromion, crotch, omphalion, ...) and those it
// does not, or names where the template's proportions are not the
// population's, by rules (left side: +y). Internal to shape_from_measurements/.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "core/error.h"

namespace d3p {

// The measurements' landmark slots.
enum MeasurementLandmark {
  kHeadVertex,
  kAcromion,
  kRightAcromion,
  kAxilla,
  kCervicale,
  kBust,
  kCrotch,
  kIliocristale,
  kPatella,
  kMalleolus,
  kSuprasternale,
  kTenthRib,
  kTrochanterion,
  kOmphalion,
  kStylion,
  kRadiale,
  kButtock,
  kNeckSide,
  kBackWaist,
  kOlecranon,
  kEye,
  kNose,
  kNeckBaseBack,
  kNeckBaseFront,
  kNumLandmarkSlots
};

// The skeleton joints the measurements read, by slot.
enum JointSlot {
  kShoulderJoint,
  kElbowJoint,
  kWristJoint,
  kNeckJoint,
  kHeadTopJoint,
  kNumJointSlots
};

// Charts of the left limbs, whose sections the single-side girths cut.
inline bool IsLeftUpperArm(int c) {
  return c == kChartLeftUpperArmFront || c == kChartLeftUpperArmBack;
}
inline bool IsLeftLowerArm(int c) {
  return c == kChartLeftLowerArmFront || c == kChartLeftLowerArmBack;
}
inline bool IsLeftUpperLeg(int c) {
  return c == kChartLeftUpperLegBack || c == kChartLeftUpperLegFront;
}
inline bool IsLeftLowerLeg(int c) {
  return c == kChartLeftLowerLegBack || c == kChartLeftLowerLegFront;
}

// Whether a vertex with these chart bits (bit c: a triangle of chart c) is in a chart `predicate`
// accepts.
template <typename Predicate>
bool HasChart(std::uint32_t vertex_charts, Predicate&& predicate) {
  for (int c = 1; c <= kNumCharts; ++c) {
    if ((vertex_charts >> c & 1) && predicate(c)) return true;
  }
  return false;
}

// The vertex i < n that `allowed` accepts with the highest `score`; throws
// d3p::Error naming `what` when none is allowed.
template <typename Score, typename Allowed>
int BestVertex(int n, Score&& score, Allowed&& allowed, const char* what) {
  int pick = -1;
  double top = -1e300;
  for (int i = 0; i < n; ++i) {
    if (!allowed(i)) continue;
    const double s = score(i);
    if (s > top) {
      top = s;
      pick = i;
    }
  }
  D3P_REQUIRE(pick >= 0) << "measurement landmark rule found no vertex: " << what;
  return pick;
}

// Every slot but kNeckSide (the neck-base section places it), by
// MeasurementLandmark; `vertex_charts` per vertex, `rest_joints` the
// skeleton's rest joints, `joints` by JointSlot. `floor_z` gets the rest
// mesh's lowest height.
std::vector<int> FindMeasurementLandmarks(const BodyModel& model,
                                          const std::vector<std::uint32_t>& vertex_charts,
                                          const std::vector<Eigen::Vector3d>& rest_joints,
                                          const std::vector<int>& joints, double* floor_z);

}  // namespace d3p
