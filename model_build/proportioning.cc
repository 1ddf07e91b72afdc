#include "model_build/proportioning.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "body/section_geometry.h"
#include "body/surface_quality.h"
#include "core/ansur.h"

namespace d3p {

std::vector<bool> TrunkAndLegTriangles(const BodyModel& model) {
  std::vector<bool> include(model.triangles.size());
  for (size_t t = 0; t < include.size(); ++t) {
    const int c = model.triangle_charts[t];
    include[t] = !IsArmOrHandChart(c);
  }
  return include;
}

std::map<std::string, double> ProportionMeasurements(const BodyModel& model,
                                                     const std::vector<Eigen::Vector3d>& v) {
  const auto [floor, top] = HeightRange(v);
  auto at = [&](const char* landmark) { return v[model.LandmarkVertex(landmark)]; };
  const std::vector<bool> trunk = TrunkAndLegTriangles(model);
  auto girth = [&](const char* landmark) {
    return ConvexPerimeter(HorizontalSection(v, model.triangles, trunk, at(landmark).z()));
  };
  std::map<std::string, double> m;
  m["stature"] = top - floor;
  m["crotchheight"] = at("crotch").z() - floor;
  m["acromialheight"] = at("left_acromion").z() - floor;
  m["biacromialbreadth"] = (at("left_acromion") - at("right_acromion")).norm();
  m["sleeveoutseam"] = (at("left_acromion") - at("left_radiale")).norm() +
                       (at("left_radiale") - at("left_stylion")).norm();
  m["chestcircumference"] = girth("bust_point");
  m["waistcircumference"] = girth("omphalion");
  m["buttockcircumference"] = girth("buttock_point");
  for (auto& [name, value] : m) value *= 1000;
  return m;
}

const std::vector<std::string>& ProportionColumns() {
  static const std::vector<std::string> c = {
      "stature",       "crotchheight",       "acromialheight",     "biacromialbreadth",
      "sleeveoutseam", "chestcircumference", "waistcircumference", "buttockcircumference"};
  return c;
}

void SetShapeSigmasFromAnsur(BodyModel* m, const std::filesystem::path& male,
                             const std::filesystem::path& female) {
  const std::vector<std::string> columns = {"stature",
                                            "acromialheight",
                                            "crotchheight",
                                            "biacromialbreadth",
                                            "acromionradialelength",
                                            "radialestylionlength",
                                            "kneeheightmidpatella",
                                            "tragiontopofhead",
                                            "chestbreadth",
                                            "chestdepth",
                                            "waistbreadth",
                                            "waistdepth",
                                            "hipbreadth",
                                            "buttockdepth",
                                            "neckcircumference",
                                            "neckcircumferencebase",
                                            "bicepscircumferenceflexed",
                                            "thighcircumference",
                                            "lowerthighcircumference",
                                            "calfcircumference",
                                            "anklecircumference",
                                            "wristcircumference",
                                            "headcircumference",
                                            "footlength",
                                            "shouldercircumference",
                                            "buttockcircumference"};
  const auto mean = AnsurPooledMeans({male, female}, columns);
  // Each file read once per percentile, for every column at once.
  const auto p16m = AnsurPercentiles(male, columns, 15.87),
             p84m = AnsurPercentiles(male, columns, 84.13);
  const auto p16f = AnsurPercentiles(female, columns, 15.87),
             p84f = AnsurPercentiles(female, columns, 84.13);
  auto cv = [&](const std::string& c) {
    // Half the 16–84 range of each sex, averaged: the within-sex spread, relative to the pooled
    // mean.
    return 0.25 * ((p84m.at(c) - p16m.at(c)) + (p84f.at(c) - p16f.at(c))) / mean.at(c);
  };
  const double overall = cv("stature");
  auto part = [&](double c) { return std::sqrt(std::max(c * c - overall * overall, 0.0004)); };
  m->alpha[m->AlphaIndex("overall")].sigma = overall;
  const std::pair<const char*, const char*> alpha_columns[] = {
      {"torso", "acromialheight"},
      {"neck_head", "tragiontopofhead"},
      {"shoulder_width", "biacromialbreadth"},
      {"upper_arm", "acromionradialelength"},
      {"forearm", "radialestylionlength"},
      {"thigh", "crotchheight"},
      {"shin", "kneeheightmidpatella"}};
  for (const auto& [name, column] : alpha_columns)
    m->alpha[m->AlphaIndex(name)].sigma = part(cv(column));
  // β directions with a matching survey column; the others keep their table's σ.
  const std::pair<const char*, const char*> beta_columns[] = {
      {"chest_breadth", "chestbreadth"},
      {"chest_depth", "chestdepth"},
      {"waist_breadth", "waistbreadth"},
      {"waist_depth", "waistdepth"},
      {"hip_breadth", "hipbreadth"},
      {"hip_depth", "buttockdepth"},
      {"neck_girth", "neckcircumference"},
      {"neck_base_girth", "neckcircumferencebase"},
      {"deltoid", "shouldercircumference"},
      {"upper_arm_girth", "bicepscircumferenceflexed"},
      {"thigh_girth", "thighcircumference"},
      {"lower_thigh_girth", "lowerthighcircumference"},
      {"calf_girth", "calfcircumference"},
      {"ankle_girth", "anklecircumference"},
      {"wrist_girth", "wristcircumference"},
      {"head_size", "headcircumference"},
      {"foot_size", "footlength"}};
  for (const auto& [name, column] : beta_columns)
    m->beta[m->BetaIndex(name)].sigma = cv(column) / 0.10;
}

}  // namespace d3p
