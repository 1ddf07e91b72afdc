#include "model_build/proportioning.h"

#include <algorithm>

#include "body/section_geometry.h"
#include "core/ansur.h"

#include <cmath>

namespace d3p {

std::vector<bool> TrunkAndLegTriangles(const BodyModel& model) {
  std::vector<bool> include(model.triangles.size());
  for (size_t t = 0; t < include.size(); ++t) {
    const int c = model.triangle_charts[t];
    include[t] = !(c == 3 || c == 4 || (c >= 15 && c <= 22));
  }
  return include;
}

std::map<std::string, double> ProportionMeasurements(const BodyModel& model, const std::vector<Eigen::Vector3d>& v) {
  double floor = 1e300, top = -1e300;
  for (const auto& p : v) {
    floor = std::min(floor, p.z());
    top = std::max(top, p.z());
  }
  auto at = [&](const char* landmark) { return v[model.LandmarkVertex(landmark)]; };
  const std::vector<bool> trunk = TrunkAndLegTriangles(model);
  auto girth = [&](const char* landmark) { return ConvexPerimeter(HorizontalSection(v, model.triangles, trunk, at(landmark).z())); };
  std::map<std::string, double> m;
  m["stature"] = top - floor;
  m["crotchheight"] = at("crotch").z() - floor;
  m["acromialheight"] = at("left_acromion").z() - floor;
  m["biacromialbreadth"] = (at("left_acromion") - at("right_acromion")).norm();
  m["sleeveoutseam"] = (at("left_acromion") - at("left_radiale")).norm() + (at("left_radiale") - at("left_stylion")).norm();
  m["chestcircumference"] = girth("bust_point");
  m["waistcircumference"] = girth("omphalion");
  m["buttockcircumference"] = girth("buttock_point");
  for (auto& [name, value] : m) value *= 1000;
  return m;
}

const std::vector<std::string>& ProportionColumns() {
  static const std::vector<std::string> c = {"stature", "crotchheight", "acromialheight", "biacromialbreadth",
                                             "sleeveoutseam", "chestcircumference", "waistcircumference", "buttockcircumference"};
  return c;
}

void SetShapeSigmasFromAnsur(BodyModel* m, const std::filesystem::path& male, const std::filesystem::path& female) {
  const std::vector<std::string> columns = {"stature", "acromialheight", "crotchheight", "biacromialbreadth", "acromionradialelength",
                                            "radialestylionlength", "kneeheightmidpatella", "tragiontopofhead",
                                            "chestbreadth", "chestdepth", "waistbreadth", "waistdepth", "hipbreadth", "buttockdepth",
                                            "neckcircumference", "neckcircumferencebase", "bicepscircumferenceflexed",
                                            "thighcircumference", "lowerthighcircumference", "calfcircumference", "anklecircumference",
                                            "headcircumference", "footlength", "shouldercircumference", "buttockcircumference"};
  const auto mean = AnsurPooledMeans({male, female}, columns);
  // Each file read once per percentile, for every column at once.
  const auto p16m = AnsurPercentiles(male, columns, 15.87), p84m = AnsurPercentiles(male, columns, 84.13);
  const auto p16f = AnsurPercentiles(female, columns, 15.87), p84f = AnsurPercentiles(female, columns, 84.13);
  auto cv = [&](const std::string& c) {
    // Half the 16–84 range of each sex, averaged: the within-sex spread, relative to the pooled mean.
    return 0.25 * ((p84m.at(c) - p16m.at(c)) + (p84f.at(c) - p16f.at(c))) / mean.at(c);
  };
  const double overall = cv("stature");
  auto part = [&](double c) { return std::sqrt(std::max(c * c - overall * overall, 0.0004)); };
  const double a[kNumBoneScales] = {overall, part(cv("acromialheight")), part(cv("tragiontopofhead")), part(cv("biacromialbreadth")),
                                    part(cv("acromionradialelength")), part(cv("radialestylionlength")), part(cv("crotchheight")),
                                    part(cv("kneeheightmidpatella"))};
  for (int k = 0; k < kNumBoneScales; ++k) m->alpha[k].sigma = a[k];
  const char* beta_columns[kNumShapeOffsets] = {"chestbreadth", "chestdepth", nullptr, nullptr, "waistbreadth", "waistdepth", nullptr,
                                                "hipbreadth", "buttockdepth", nullptr, nullptr, nullptr, "neckcircumference",
                                                "neckcircumferencebase", "shouldercircumference", "bicepscircumferenceflexed",
                                                nullptr, nullptr, "thighcircumference", "lowerthighcircumference", nullptr,
                                                "calfcircumference", "anklecircumference", "headcircumference", nullptr, "footlength"};
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (beta_columns[k]) m->beta[k].sigma = cv(beta_columns[k]) / 0.10;  // else the direction's own (shape_space.cc)
  }
}

}  // namespace d3p
