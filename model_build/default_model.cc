#include "model_build/default_model.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "body/chart_assignment.h"
#include "body/chart_flattening.h"
#include "body/mesh_topology.h"
#include "body/skinning.h"
#include "core/ansur.h"
#include "core/error.h"
#include "core/logging.h"
#include "model_build/landmark_rules.h"
#include "model_build/population_centre.h"
#include "model_build/proportioning.h"
#include "model_build/shape_space.h"
#include "model_build/template_body.h"

namespace d3p {
namespace {

// Bakes α, β into the rest mesh and joints, feet back on the floor.
void Bake(BodyModel* m, const BoneScaleVector& alpha, const ShapeOffsetVector& beta) {
  SkinningEvaluator e(Skeleton::Default(), m->rest, m->mesh);
  e.Evaluate(PoseVector::Zero(), alpha, beta);
  double floor = 1e300;
  for (const auto& p : e.vertices()) floor = std::min(floor, p.z());
  const Eigen::Vector3d lift(0, 0, -floor);
  for (int i = 0; i < m->num_vertices(); ++i) m->mesh.rest_vertices[i] = e.vertices()[i] + lift;
  for (int j = 0; j < Skeleton::Default().num_joints(); ++j)
    m->rest.joint_positions[j] = e.kinematics().JointPosition(j) + lift;
}

// Bake, then make the body exactly symmetric again and smooth apart what
// the bake pressed into itself (MakeHuman's mixed sex targets press some
// toes into each other).
void BakeSymmetric(BodyModel* m, const BoneScaleVector& alpha, const ShapeOffsetVector& beta,
                   const std::vector<int>& vertex_mirror) {
  Bake(m, alpha, beta);
  Symmetrize(m, vertex_mirror);  // removes rounding differences between the sides
  const auto left = RelaxSelfIntersections(&m->mesh.rest_vertices, m->triangles);
  if (!left.empty())
    throw Error("build-default: " + std::to_string(left.size()) +
                " self-intersections remain at rest");
  Symmetrize(m, vertex_mirror);
}

// Step 1: the population's sex ratio and the eight proportioning means.
std::string ReadPopulation(const std::filesystem::path& male_csv,
                           const std::filesystem::path& female_csv, DefaultModelSummary* r) {
  int male = 0, female = 0;
  AnsurPooledMeans({male_csv}, {"stature"}, &male);
  AnsurPooledMeans({female_csv}, {"stature"}, &female);
  r->targets_mm = AnsurPooledMeans({male_csv, female_csv}, ProportionColumns(), &r->ansur_subjects);
  r->male_share = static_cast<double>(male) / (male + female);
  return "ANSUR II: " + std::to_string(male) + " men, " + std::to_string(female) + " women";
}

// Step 3: the weight-target amount that best matches the three trunk girths
// (golden section on [0, 1]; each step keeps one interior point and its
// value: one new evaluation per step).
double FitWeightTarget(const MakeHumanAssets& assets, const MakeHumanMix& mix, const BodyModel& m,
                       const std::vector<int>& vertex_mirror,
                       const std::map<std::string, double>& targets_mm) {
  auto girth_error = [&](double weight) {
    BodyModel trial = BuildTemplateBody(assets, mix.Offsets(weight)).model;
    Symmetrize(&trial, vertex_mirror);
    trial.triangle_charts = m.triangle_charts;
    trial.landmarks = m.landmarks;
    const auto got = ProportionMeasurements(trial, trial.mesh.rest_vertices);
    double e = 0;
    for (const char* c : {"chestcircumference", "waistcircumference", "buttockcircumference"}) {
      e += std::pow(got.at(c) / targets_mm.at(c) - 1, 2);
    }
    return e;
  };
  double lo = 0, hi = 1;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double fa = girth_error(a), fb = girth_error(b);
  for (int it = 0; it < 14; ++it) {
    if (fa < fb) {
      hi = b;
      b = a;
      fb = fa;
      a = hi - g * (hi - lo);
      fa = girth_error(a);
    } else {
      lo = a;
      a = b;
      fa = fb;
      b = lo + g * (hi - lo);
      fb = girth_error(b);
    }
  }
  return 0.5 * (lo + hi);
}

// Step 4: the β directions and the α/β that meet the eight means exactly
// (Gauss–Newton, numeric Jacobian), baked in. Until the centring is baked
// in, the template's directions (shape_space.h).
std::string ProportionToMeans(BodyModel* model, const std::map<std::string, double>& targets_mm,
                              const std::vector<int>& vertex_mirror) {
  BodyModel& m = *model;
  m.alpha = AlphaParameterTable();
  m.beta = BetaParameterTable(ShapeDirections::kCentring);
  m.mesh.shape_basis = BuildShapeBasis(m, ShapeDirections::kCentring);
  // The eight unknowns: five bone-scale groups (no overall scale: it would
  // trade off against the groups) and the trunk's breadth and depth at three heights.
  const std::vector<std::vector<int>> alpha_of = {
      {m.AlphaIndex("torso")},
      {m.AlphaIndex("neck_head")},
      {m.AlphaIndex("shoulder_width")},
      {m.AlphaIndex("upper_arm"), m.AlphaIndex("forearm")},
      {m.AlphaIndex("thigh"), m.AlphaIndex("shin")}};
  const std::vector<std::vector<int>> beta_of = {
      {m.BetaIndex("chest_breadth"), m.BetaIndex("chest_depth")},
      {m.BetaIndex("waist_breadth"), m.BetaIndex("waist_depth")},
      {m.BetaIndex("hip_breadth"), m.BetaIndex("hip_depth")}};
  auto unpack = [&](const Eigen::VectorXd& x, BoneScaleVector* a, ShapeOffsetVector* b) {
    a->setZero();
    b->setZero();
    for (size_t g = 0; g < alpha_of.size(); ++g) {
      for (int k : alpha_of[g]) (*a)[k] = x[g];
    }
    for (size_t g = 0; g < beta_of.size(); ++g) {
      for (int k : beta_of[g]) (*b)[k] = x[alpha_of.size() + g];
    }
  };
  SkinningEvaluator evaluator(Skeleton::Default(), m.rest, m.mesh);
  auto residual = [&](const Eigen::VectorXd& x) {
    BoneScaleVector a;
    ShapeOffsetVector b;
    unpack(x, &a, &b);
    evaluator.Evaluate(PoseVector::Zero(), a, b);
    const auto got = ProportionMeasurements(m, evaluator.vertices());
    Eigen::VectorXd res(ProportionColumns().size());
    for (size_t i = 0; i < ProportionColumns().size(); ++i)
      res[i] = got.at(ProportionColumns()[i]) / targets_mm.at(ProportionColumns()[i]) - 1;
    return res;
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(8);
  for (int it = 0; it < 12; ++it) {
    const Eigen::VectorXd f0 = residual(x);
    if (f0.cwiseAbs().maxCoeff() < 1e-4) break;
    Eigen::MatrixXd jac(f0.size(), x.size());
    for (int k = 0; k < x.size(); ++k) {
      Eigen::VectorXd xp = x;
      xp[k] += 1e-4;
      jac.col(k) = (residual(xp) - f0) / 1e-4;
    }
    const Eigen::MatrixXd jtj =
        jac.transpose() * jac + 1e-6 * Eigen::MatrixXd::Identity(x.size(), x.size());
    x -= jtj.ldlt().solve(jac.transpose() * f0);
  }
  BoneScaleVector a;
  ShapeOffsetVector b;
  unpack(x, &a, &b);
  BakeSymmetric(&m, a, b, vertex_mirror);
  std::ostringstream s;
  s << "proportioned: alpha " << a.transpose() << ", beta chest/waist/hips " << x[5] << " " << x[6]
    << " " << x[7];
  return s.str();
}

// Step 6: the shape fit to the pooled means of all 44 measurements, baked in
// round by round.
void CentreOnPopulation(BodyModel* m, const std::filesystem::path& ansur_dir, int rounds,
                        const std::vector<int>& vertex_mirror, DefaultModelSummary* r) {
  for (int round = 0; round < rounds; ++round) {
    const BodyParameters c = FitAnsurCentre(*m, ansur_dir, &r->last_centre_fit);
    r->centre.alpha += c.alpha;  // small steps: their sum is what was baked in, to first order
    r->centre.beta += c.beta;
    BakeSymmetric(m, c.alpha, c.beta, vertex_mirror);
    m->mesh.shape_basis = BuildShapeBasis(*m, ShapeDirections::kCentring);
    std::ostringstream s;
    s << "centred (round " << round + 1 << "): alpha " << c.alpha.transpose() << ", beta "
      << c.beta.transpose();
    r->log.push_back(s.str());
    D3P_LOG(kDebug) << s.str();
  }
}

}  // namespace

bool DefaultModelOptions::Check(std::string* why) const {
  if (centre_rounds < 0) {
    *why = "centre_rounds must be 0 or more (got " + std::to_string(centre_rounds) + ")";
    return false;
  }
  return true;
}

std::string DefaultModelSummary::BriefReport() const {
  std::ostringstream out;
  out << "measurement                 ANSUR II mean (mm)   model (mm)   difference\n";
  for (const auto& [name, target] : targets_mm) {
    const double got = model_mm.at(name);
    out << std::left << std::setw(28) << name << std::right << std::setw(10) << std::fixed
        << std::setprecision(1) << target << std::setw(16) << got << std::setw(11)
        << std::setprecision(2) << 100 * (got / target - 1) << " %\n";
  }
  return out.str();
}

BodyModel BuildDefaultBodyModel(const DefaultModelOptions& options, DefaultModelSummary* summary) {
  std::string why;
  if (!options.Check(&why)) throw Error("build-default: " + why);
  DefaultModelSummary local;
  DefaultModelSummary& r = summary ? *summary : local;
  const std::filesystem::path mh = options.data_dir / "makehuman",
                              ansur = options.data_dir / "ansur2";
  const auto [male_csv, female_csv] = AnsurSharedFiles(ansur);
  for (const auto& p : {mh / "3dobjs/base.obj", male_csv, female_csv}) {
    if (!std::filesystem::exists(p))
      throw Error("build-default: missing " + p.string() + " (the shared data folder is " +
                  options.data_dir.string() + ")");
  }
  const bool centred = options.centre_rounds > 0;
  ProgressReporter progress(options.progress, "build default body model", centred ? 7 : 6);
  auto step = [&](const std::string& line) {
    r.log.push_back(line);
    D3P_LOG(kDebug) << line;
    progress.Advance();
  };
  // 1. The population.
  step(ReadPopulation(male_csv, female_csv, &r));
  // 2. MakeHuman at the population's sex ratio, A-pose, subdivided, symmetric; charts and
  // landmarks.
  const MakeHumanAssets assets = LoadMakeHumanAssets(mh);
  const MakeHumanMix mix(assets, mh, r.male_share);
  const auto rulers = ReadMakeHumanRulers(mh / "measurement_rulers.json");
  TemplateBody raw = BuildTemplateBody(assets, mix.Offsets(0));
  BodyModel& m = raw.model;
  const std::vector<int> vertex_mirror = TemplateVertexMirror(assets, raw);
  const std::vector<int> triangle_mirror = MirrorTriangleMap(m.triangles, vertex_mirror);
  Symmetrize(&m, vertex_mirror);
  m.triangle_charts =
      AssignCharts(Skeleton::Default(), m.rest, m.mesh, m.triangles, triangle_mirror);
  m.landmarks = FindTemplateLandmarks(m, rulers, vertex_mirror);
  step("MakeHuman mixed, A-pose, " + std::to_string(m.num_vertices()) +
       " vertices, charts and landmarks");
  // 3. The weight-target amount.
  r.weight_target = FitWeightTarget(assets, mix, m, vertex_mirror, r.targets_mm);
  {
    BodyModel fitted = BuildTemplateBody(assets, mix.Offsets(r.weight_target)).model;
    Symmetrize(&fitted, vertex_mirror);
    fitted.triangle_charts = m.triangle_charts;
    fitted.landmarks = m.landmarks;
    m = std::move(fitted);
  }
  step("weight target " + FormatDouble(r.weight_target));
  // 4. Proportioned on the eight means.
  step(ProportionToMeans(&m, r.targets_mm, vertex_mirror));
  // 5. The β basis again, on the proportioned body; 1σ sizes.
  m.mesh.shape_basis = BuildShapeBasis(m, ShapeDirections::kCentring);
  SetShapeSigmasFromAnsur(&m, male_csv, female_csv);
  // 6. The centre baked in (then the basis once more, on the centred body);
  //    then the shape space's directions: the centring's stand-in gives way.
  CentreOnPopulation(&m, ansur, options.centre_rounds, vertex_mirror, &r);
  const auto shapes = BetaParameterTable();
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (m.beta[k].name != shapes[k].name) m.beta[k] = shapes[k];
  }
  m.mesh.shape_basis = BuildShapeBasis(m);
  if (centred) step("centred on the population");
  // 7. UVs, keypoints.
  std::vector<ChartUvStats> stats;
  m.corner_uvs = ParameterizeCharts(m.mesh.rest_vertices, m.triangles, m.triangle_charts,
                                    vertex_mirror, triangle_mirror, &stats);
  step("charts flattened");
  m.keypoints = DefineKeypoints(m);
  r.model_mm = ProportionMeasurements(m, m.mesh.rest_vertices);
  m.name = "d3p-default";
  m.provenance =
      "d3p body build-default (deterministic" +
      std::string(centred ? "; the centring's shape fit is seeded" : ", no random choices") +
      ") from MakeHuman 1.x CC0 hm08 base mesh, default skeleton weights and macro targets, and "
      "the ANSUR II pooled means of " +
      std::to_string(r.ansur_subjects) + " subjects (shared 2/3 split); male share " +
      FormatDouble(r.male_share) + ", weight target " + FormatDouble(r.weight_target) +
      (centred ? "; centred on the shape fit to the means of all 44 tape measurements (" +
                     std::to_string(options.centre_rounds) + " rounds)"
               : "");
  if (!m.Check(&why)) throw Error("build-default produced an invalid model: " + why);
  step("done");
  progress.Finish();
  return m;
}

}  // namespace d3p
