#include "model_build/default_model.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "body/chart_assignment.h"
#include "body/chart_flattening.h"
#include "body/displacement_smoothing.h"
#include "body/mesh_topology.h"
#include "body/section_geometry.h"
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

constexpr double kBakeSmoothing = 0.06;  // m
constexpr double kMaxWeightTarget = 2;
// The centre's box: the first round's, then the later rounds' (which fit the
// landmarks where the bake moved them); their sum bounds what is baked in.
constexpr double kCentreBound = 3;  // the centring's box, ±σ
// The armpit's skinning weights (SmoothTrunkArmWeights): the vertices of
// both trunk and arm and 8 rings round them, 300 rounds of diffusion (a
// reach of about 12 rings, 10 cm).
constexpr int kArmpitWeightRings = 8, kArmpitWeightRounds = 300;
// Centring rounds in the final shape space, each after the sexes' reading offsets.
constexpr int kSexOffsetCentreRounds = 2;
// The survey's trunk that the MakeHuman amounts are fitted to.
constexpr const char* kTrunkColumns[] = {"chestcircumference",   "waistcircumference",
                                         "buttockcircumference", "chestdepth",
                                         "waistbreadth",         "waistdepth"};

// Bakes α, β into the rest mesh and joints, feet back on the floor. What
// the bake moves is smoothed over kBakeSmoothing along the skin first: the
// bone scalings blend rigid transforms across the armpits and groin, where
// unsmoothed they fold the skin.
void Bake(BodyModel* m, const BoneScaleVector& alpha, const ShapeOffsetVector& beta) {
  SkinningEvaluator e(Skeleton::Default(), m->rest, m->mesh);
  e.Evaluate(PoseVector::Zero(), alpha, beta);
  auto& rest = m->mesh.rest_vertices;
  std::vector<Eigen::Vector3d> moved(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) moved[i] = e.vertices()[i] - rest[i];
  moved = DisplacementSmoother(rest, m->triangles, kBakeSmoothing).Smooth(moved);
  double floor = 1e300;
  for (size_t i = 0; i < rest.size(); ++i) floor = std::min(floor, rest[i].z() + moved[i].z());
  const Eigen::Vector3d lift(0, 0, -floor);
  for (int i = 0; i < m->num_vertices(); ++i) rest[i] += moved[i] + lift;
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
  const int sharp =
      CreaseRelaxer(m->num_vertices(), m->triangles, TorsoAndLimbTriangles(*m), kCreaseRelaxDegrees)
          .RelaxVertices(&m->mesh.rest_vertices);
  if (sharp > 0)
    throw Error("build-default: " + std::to_string(sharp) + " torso and limb edges stay above " +
                FormatDouble(kCreaseRelaxDegrees) + " degrees after relaxing");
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

// Step 3: the amounts of MakeHuman's weight and muscle targets whose trunk
// best meets the survey's: the chest, waist and buttock girths and the
// chest's and waist's breadth and depth (relative errors, squared). A grid
// over weight 0..2 (beyond 1 the artists' field extrapolated) and muscle
// 0..1, then two finer 3×3 grids round the best point.
MakeHumanAmounts FitTrunkTargets(const SmoothTemplateBuilder& builder, const MakeHumanMix& mix,
                                 const BodyModel& m, const std::vector<int>& vertex_mirror,
                                 const std::map<std::string, double>& targets_mm) {
  const std::vector<bool> trunk = TrunkAndLegTriangles(m);
  auto error = [&](const MakeHumanAmounts& amounts) {
    BodyModel trial = builder.Build(mix.Offsets(amounts)).model;
    Symmetrize(&trial, vertex_mirror);
    trial.triangle_charts = m.triangle_charts;
    trial.landmarks = m.landmarks;
    const auto& v = trial.mesh.rest_vertices;
    auto got = ProportionMeasurements(trial, v);
    for (const auto& [landmark, name] :
         {std::pair{"bust_point", "chest"}, {"omphalion", "waist"}}) {
      const auto section =
          HorizontalSection(v, trial.triangles, trunk, v[trial.LandmarkVertex(landmark)].z());
      Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
      for (const auto& p : section) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      got[std::string(name) + "depth"] = 1000 * (hi.x() - lo.x());
      got[std::string(name) + "breadth"] = 1000 * (hi.y() - lo.y());
    }
    double e = 0;
    for (const char* c : kTrunkColumns) e += std::pow(got.at(c) / targets_mm.at(c) - 1, 2);
    return e;
  };
  MakeHumanAmounts best;
  double best_error = 1e300;
  double weight_step = 0.25, muscle_step = 0.25;
  std::vector<MakeHumanAmounts> grid;
  for (int w = 0; w <= 8; ++w) {
    for (int u = 0; u <= 4; ++u) grid.push_back({w * weight_step, u * muscle_step});
  }
  for (int level = 0; level < 3; ++level) {
    for (const MakeHumanAmounts& a : grid) {
      const double e = error(a);
      if (e < best_error) {
        best_error = e;
        best = a;
      }
    }
    weight_step /= 2;
    muscle_step /= 2;
    grid.clear();
    for (int dw = -1; dw <= 1; ++dw) {
      for (int du = -1; du <= 1; ++du) {
        const MakeHumanAmounts a{std::clamp(best.weight + dw * weight_step, 0.0, kMaxWeightTarget),
                                 std::clamp(best.muscle + du * muscle_step, 0.0, 1.0)};
        if (dw != 0 || du != 0) grid.push_back(a);
      }
    }
  }
  return best;
}

// Step 4: the β directions and the α/β that meet the eight means exactly
// (Gauss–Newton, numeric Jacobian), baked in. Until the centring is baked
// in, the template's directions (shape_space.h).
std::string ProportionToMeans(BodyModel* model, const std::map<std::string, double>& targets_mm,
                              const std::vector<int>& vertex_mirror) {
  BodyModel& m = *model;
  m.alpha = AlphaParameterTable();
  m.beta = BetaParameterTable(ShapeDirections::kCentring);
  m.mesh.shape_basis = BuildShapeBasis(m, {}, ShapeDirections::kCentring);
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
    const BodyParameters c = FitAnsurCentre(*m, ansur_dir, kCentreBound, &r->last_centre_fit);
    r->centre.alpha += c.alpha;  // small steps: their sum is what was baked in, to first order
    r->centre.beta += c.beta;
    BakeSymmetric(m, c.alpha, c.beta, vertex_mirror);
    m->mesh.shape_basis = BuildShapeBasis(*m, {}, ShapeDirections::kCentring);
    std::ostringstream s;
    s << "centred (round " << round + 1 << "): alpha " << c.alpha.transpose() << ", beta "
      << c.beta.transpose();
    r->log.push_back(s.str());
    D3P_LOG(kDebug) << s.str();
  }
}

// Step 6, continued: each sex's reading offsets, then the centre again in
// the final shape space, round by round. The offsets, found on each sex's
// fitted mean, move the mix's readings at β = 0 from the pooled means (the
// readings are not linear in the shape); the centre moves the body back
// onto them, and the sexes' fits with it.
void CentreWithSexOffsets(BodyModel* m, const std::filesystem::path& ansur_dir,
                          const std::vector<Eigen::Vector3d>& sex_field,
                          const std::vector<int>& vertex_mirror, int rounds,
                          DefaultModelSummary* r) {
  for (int round = 0;; ++round) {
    r->sex_measurement_offsets_mm = SetSexMeasurementOffsets(m, ansur_dir, kCentreBound);
    for (const auto& [sex, offsets] : r->sex_measurement_offsets_mm) {
      std::ostringstream s;
      s << SexName(sex) << " measurement offsets (mm, round " << round + 1 << "):";
      for (const auto& [name, mm] : offsets) s << " " << name << " " << FormatDouble(mm);
      r->log.push_back(s.str());
      D3P_LOG(kDebug) << s.str();
    }
    if (round == rounds) return;
    const BodyParameters c = FitAnsurCentre(*m, ansur_dir, kCentreBound, &r->last_centre_fit);
    r->centre.alpha += c.alpha;
    r->centre.beta += c.beta;
    BakeSymmetric(m, c.alpha, c.beta, vertex_mirror);
    m->mesh.shape_basis = BuildShapeBasis(*m, sex_field);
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
  const SmoothTemplateBuilder builder(assets);
  TemplateBody raw = builder.Build(mix.Offsets(MakeHumanAmounts{}));
  BodyModel& m = raw.model;
  const std::vector<int> vertex_mirror = TemplateVertexMirror(assets, raw);
  const std::vector<int> triangle_mirror = MirrorTriangleMap(m.triangles, vertex_mirror);
  Symmetrize(&m, vertex_mirror);
  m.triangle_charts =
      AssignCharts(Skeleton::Default(), m.rest, m.mesh, m.triangles, triangle_mirror);
  m.landmarks = FindTemplateLandmarks(m, rulers, vertex_mirror);
  r.template_quality = MeasureSurfaceQuality(m, m.mesh.rest_vertices);
  step("MakeHuman mixed, A-pose, " + std::to_string(m.num_vertices()) +
       " vertices, charts and landmarks");
  // 3. The weight-target amount.
  {
    const auto [male_csv, female_csv] = AnsurSharedFiles(ansur);
    const auto trunk_mm = AnsurPooledMeans(
        {male_csv, female_csv},
        std::vector<std::string>(std::begin(kTrunkColumns), std::end(kTrunkColumns)));
    r.makehuman = FitTrunkTargets(builder, mix, m, vertex_mirror, trunk_mm);
  }
  // The sex direction: the male targets' body against the female's, at that
  // weight, in the template's rest frame (symmetric: both are), the woman
  // scaled about the floor to the man's stature. The field is then a shape
  // at one size: the joints do not move with β, and MakeHuman's woman is
  // 9% smaller, which would lower a woman's trunk and shoulders below a
  // neck and head of the man's size; her size is the bone scales'.
  std::vector<Eigen::Vector3d> sex_field;
  {
    BodyModel male = builder.Build(mix.Offsets(r.makehuman, 1)).model,
              female = builder.Build(mix.Offsets(r.makehuman, 0)).model;
    Symmetrize(&male, vertex_mirror);
    Symmetrize(&female, vertex_mirror);
    const auto& man = male.mesh.rest_vertices;
    const auto& woman = female.mesh.rest_vertices;
    const auto [man_floor, man_top] = HeightRange(man);
    const auto [woman_floor, woman_top] = HeightRange(woman);
    const double scale = (man_top - man_floor) / (woman_top - woman_floor);
    r.female_to_male_scale = scale;
    const Eigen::Vector3d man_base(0, 0, man_floor), woman_base(0, 0, woman_floor);
    sex_field.resize(man.size());
    for (size_t i = 0; i < man.size(); ++i)
      sex_field[i] = (man[i] - man_base) - scale * (woman[i] - woman_base);
  }
  {
    BodyModel fitted = builder.Build(mix.Offsets(r.makehuman)).model;
    Symmetrize(&fitted, vertex_mirror);
    fitted.triangle_charts = m.triangle_charts;
    fitted.landmarks = m.landmarks;
    m = std::move(fitted);
  }
  SmoothTrunkArmWeights(&m, kArmpitWeightRings, kArmpitWeightRounds);
  Symmetrize(&m, vertex_mirror);
  step("MakeHuman weight " + FormatDouble(r.makehuman.weight) + ", muscle " +
       FormatDouble(r.makehuman.muscle) + "; the sex field's woman scaled by " +
       FormatDouble(r.female_to_male_scale) + " to the man's stature");
  // 4. Proportioned on the eight means.
  step(ProportionToMeans(&m, r.targets_mm, vertex_mirror));
  // 5. The β basis again, on the proportioned body; 1σ sizes.
  m.mesh.shape_basis = BuildShapeBasis(m, {}, ShapeDirections::kCentring);
  SetShapeSigmasFromAnsur(&m, male_csv, female_csv);
  SetSexValues(&m, r.male_share);
  r.measurement_offsets_mm = SetMeasurementOffsets(&m, ansur);
  {
    std::ostringstream s;
    s << "measurement offsets (mm):";
    for (const auto& [name, mm] : r.measurement_offsets_mm)
      s << " " << name << " " << FormatDouble(mm);
    r.log.push_back(s.str());
    D3P_LOG(kInfo) << s.str();
  }
  // 6. The centre baked in (then the basis once more, on the centred body);
  //    then the shape space's directions: the centring's stand-in gives way.
  CentreOnPopulation(&m, ansur, options.centre_rounds, vertex_mirror, &r);
  const auto shapes = BetaParameterTable();
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (m.beta[k].name != shapes[k].name) m.beta[k] = shapes[k];
  }
  m.mesh.shape_basis = BuildShapeBasis(m, sex_field);
  CentreWithSexOffsets(&m, ansur, sex_field, vertex_mirror, centred ? kSexOffsetCentreRounds : 0,
                       &r);
  if (centred) step("centred on the population");
  // 7. UVs, keypoints.
  std::vector<ChartUvStats> stats;
  m.corner_uvs = ParameterizeCharts(m.mesh.rest_vertices, m.triangles, m.triangle_charts,
                                    vertex_mirror, triangle_mirror, &stats);
  step("charts flattened");
  m.keypoints = DefineKeypoints(m);
  r.model_mm = ProportionMeasurements(m, m.mesh.rest_vertices);
  r.model_quality = MeasureSurfaceQuality(m, m.mesh.rest_vertices);
  {
    std::string why;
    if (!r.model_quality.Meets(SurfaceAims{}, &why))
      throw Error("build-default: the mean body's skin misses the surface aims: " + why);
  }
  r.direction_quality = MeasureDirectionSurfaces(m, kCheckedSigmas);
  for (const DirectionSurface& d : r.direction_quality) {
    if (d.quality.FoldedEdges() > 0)
      throw Error("build-default: " + std::string(d.is_shape_direction ? "beta " : "alpha ") +
                  d.name + " at " + FormatDouble(d.sigmas) + " sigma folds the skin (" +
                  std::to_string(d.quality.FoldedEdges()) + " edges past " +
                  FormatDouble(kFoldedDihedralDegrees) + " degrees)");
  }
  m.name = "d3p-default";
  m.provenance =
      "d3p body build-default (deterministic" +
      std::string(centred ? "; the centring's shape fit is seeded" : ", no random choices") +
      ") from MakeHuman 1.x CC0 hm08 base mesh, default skeleton weights and macro targets, and "
      "the ANSUR II pooled means of " +
      std::to_string(r.ansur_subjects) + " subjects (shared 2/3 split); male share " +
      FormatDouble(r.male_share) + ", MakeHuman weight " + FormatDouble(r.makehuman.weight) +
      " and muscle " + FormatDouble(r.makehuman.muscle) + " (targets smoothed over " +
      FormatDouble(kTargetSmoothing) + " m)" +
      (centred ? "; centred on the shape fit to the means of all 44 tape measurements (" +
                     std::to_string(options.centre_rounds) + " rounds, then " +
                     std::to_string(kSexOffsetCentreRounds) +
                     " with the sexes' reading offsets in the final shape space)"
               : "");
  if (!m.Check(&why)) throw Error("build-default produced an invalid model: " + why);
  step("done");
  progress.Finish();
  return m;
}

}  // namespace d3p
