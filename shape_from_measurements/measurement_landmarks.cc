#include "shape_from_measurements/measurement_landmarks.h"

#include <algorithm>
#include <cmath>

#include "core/ansur.h"

namespace d3p {

std::vector<int> FindMeasurementLandmarks(const BodyModel& model,
                                          const std::vector<std::uint32_t>& vertex_charts,
                                          const std::vector<Eigen::Vector3d>& rest_joints,
                                          const std::vector<int>& joints, double* floor_z) {
  const std::vector<Eigen::Vector3d>& v = model.mesh.rest_vertices;
  auto has_chart = [&](int i, auto&& predicate) { return HasChart(vertex_charts[i], predicate); };
  auto best = [&](auto&& score, auto&& allowed, const char* what) {
    return BestVertex(static_cast<int>(v.size()), score, allowed, what);
  };
  std::vector<int> l(kNumLandmarkSlots, -1);
  l[kHeadVertex] = model.LandmarkVertex("head_vertex");
  l[kAcromion] = model.LandmarkVertex("left_acromion");
  l[kRightAcromion] = model.LandmarkVertex("right_acromion");
  l[kBust] = model.LandmarkVertex("bust_point");
  l[kCrotch] = model.LandmarkVertex("crotch");
  l[kPatella] = model.LandmarkVertex("left_mid_patella");
  l[kMalleolus] = model.LandmarkVertex("left_lateral_malleolus");
  l[kOmphalion] = model.LandmarkVertex("omphalion");
  l[kStylion] = model.LandmarkVertex("left_stylion");
  l[kRadiale] = model.LandmarkVertex("left_radiale");
  l[kButtock] = model.LandmarkVertex("buttock_point");
  l[kEye] = model.LandmarkVertex("left_eye");
  // The template's neck-base ring (where the neck joins the trunk all round)
  // carries the neck girths' planes; C7 and the sternal notch lie off it.
  l[kNeckBaseBack] = model.LandmarkVertex("cervicale");
  l[kNeckBaseFront] = model.LandmarkVertex("suprasternale");
  l[kNose] = model.LandmarkVertex("nose_tip");
  // Landmarks the model file does not name, or names where the template's
  // proportions are not the population's, by rules on the rest mesh (left
  // side: +y). Landmarks without a sharp feature on the template (C7, the
  // sternal notch, the tenth rib, the iliac crest, the trochanter, the
  // posterior axillary fold) sit on their anatomical curve at the height the
  // pooled ANSUR II means put them relative to stature (AnsurMeanHeightRatio).
  *floor_z = [&] {
    double z = 1e300;
    for (const auto& p : v) z = std::min(z, p.z());
    return z;
  }();
  const double stature = v[l[kHeadVertex]].z() - (*floor_z);
  auto mean_height = [&](const char* measurement) {
    return (*floor_z) + AnsurMeanHeightRatio(measurement) * stature;
  };
  // The vertex of `allowed` nearest the height, scored by `score` among those within 3 mm of it.
  auto at_height = [&](double z, auto&& score, auto&& allowed, const char* what) {
    return best(
        [&](int i) { return score(i) - 1e3 * std::max(0.0, std::abs(v[i].z() - z) - 0.003); },
        allowed, what);
  };
  const double midline = 0.003;
  // C7 can sit where the neck is in the head charts; of the back midline at
  // its height, the neck's skin, not the skull's overhang behind it.
  const double neck_x = rest_joints[joints[kNeckJoint]].x();
  l[kCervicale] = at_height(
      mean_height("cervicaleheight"), [&](int i) { return v[i].x(); },
      [&](int i) {
        return std::abs(v[i].y()) < midline && v[i].x() < neck_x &&
               (has_chart(i, IsTorsoChart) || has_chart(i, IsHeadChart));
      },
      "cervicale");
  l[kSuprasternale] = at_height(
      mean_height("suprasternaleheight"), [&](int i) { return v[i].x(); },
      [&](int i) { return std::abs(v[i].y()) < midline && has_chart(i, IsTorsoChart); },
      "suprasternale");
  auto flank = [&](const char* measurement, auto&& charts) {
    return at_height(
        mean_height(measurement), [&](int i) { return v[i].y(); },
        [&](int i) { return v[i].y() > 0 && has_chart(i, charts); }, measurement);
  };
  l[kTenthRib] = flank("tenthribheight", IsTorsoChart);
  l[kIliocristale] = flank("iliocristaleheight", IsTorsoChart);
  l[kTrochanterion] =
      flank("trochanterionheight", [](int c) { return IsTorsoChart(c) || IsLeftUpperLeg(c); });
  l[kAxilla] = at_height(
      mean_height("axillaheight"), [&](int i) { return -v[i].x(); },
      [&](int i) {
        return v[i].y() > 0 && has_chart(i, IsTorsoChart) && has_chart(i, IsLeftUpperArm);
      },
      "axilla");
  const Eigen::Vector3d omphalion = v[l[kOmphalion]];
  l[kBackWaist] = best([&](int i) { return -v[i].x(); },
                       [&](int i) {
                         return std::abs(v[i].y()) < midline &&
                                std::abs(v[i].z() - omphalion.z()) < 0.008 &&
                                has_chart(i, IsTorsoChart);
                       },
                       "back waist");
  {
    const Eigen::Vector3d el = rest_joints[joints[kElbowJoint]],
                          wr = rest_joints[joints[kWristJoint]];
    const Eigen::Vector3d arm = (wr - el).normalized();
    l[kOlecranon] = best(
        [&](int i) { return -v[i].x(); },
        [&](int i) { return std::abs(arm.dot(v[i] - el)) < 0.008 && (v[i] - el).norm() < 0.08; },
        "olecranon");
  }
  return l;
}

}  // namespace d3p
