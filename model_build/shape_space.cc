#include "model_build/shape_space.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include "body/displacement_smoothing.h"
#include "body/mesh_topology.h"
#include "body/surface_quality.h"
#include "core/ansur.h"
#include "core/error.h"

namespace d3p {
namespace {

enum Offset {
  kRadial,
  kLateral,
  kSagittal,
  kUniform,
  kBumpForward,
  kBumpBackward,
  kBumpUp,
  kShift,
  kFloorUniform,
  kSexField
};

struct Direction {
  const char* name;
  const char* description;
  Offset offset;
  double sigma =
      1;  // 1σ in its own units where no survey column gives one (SetShapeSigmasFromAnsur)
};

// The 28 directions, in β order.
constexpr std::array<Direction, kNumShapeOffsets> kDirections = {{
    {"chest_breadth", "breadth of the chest at bust height (lateral scaling)", kLateral},
    {"chest_depth", "depth of the chest at bust height (sagittal scaling)", kSagittal},
    {"bust_height", "raises the trunk's skin at bust height (chest height)", kShift, 0.5},
    {"chest_corners",
     "radial push at the chest section's four diagonals: girth without breadth or depth", kRadial},
    {"waist_breadth", "breadth at the navel (lateral scaling)", kLateral},
    {"waist_depth", "depth at the navel (sagittal scaling)", kSagittal},
    {"flank_height",
     "raises the skin of the flanks, not the midlines, between the iliac crest and the tenth rib",
     kShift, 0.5},
    {"hip_breadth", "breadth at the hip joints (lateral scaling)", kLateral},
    {"hip_depth", "depth of the front at the hip joints (sagittal scaling of the belly and groin)",
     kSagittal},
    {"buttocks", "backward bump over both buttocks and the cleft between", kBumpBackward},
    {"upper_back", "backward bump over the shoulder blades", kBumpBackward, 0.5},
    {"shoulder_slope", "raises the tops of the shoulders", kBumpUp},
    {"neck_girth", "girth of the neck (radial)", kRadial},
    {"neck_base_girth", "girth at the base of the neck (radial)", kRadial},
    {"deltoid", "girth over the deltoids (radial about the upper arm)", kRadial},
    {"upper_arm_girth", "girth of the upper arm at mid-length", kRadial},
    {"acromion_breadth", "moves both shoulder tips outward (shoulder length, biacromial breadth)",
     kShift},
    {"crotch_depth",
     "lowers the skin of trunk and thighs at crotch height (crotch height and lengths, vertical "
     "trunk)",
     kShift, 0.5},
    {"thigh_girth", "girth of the upper thigh", kRadial},
    {"lower_thigh_girth", "girth of the thigh above the knee", kRadial},
    {"hip_corners",
     "radial push at the hip section's four diagonals: girth without breadth or depth", kRadial},
    {"calf_girth", "girth of the calf", kRadial},
    {"ankle_girth", "girth above the ankle", kRadial},
    {"head_size", "size of the head (uniform scaling about its centre)", kUniform},
    {"trochanter_height", "raises the skin of trunk and thighs at the greater trochanters' height",
     kShift, 0.5},
    {"foot_size", "size of the feet (uniform scaling about the heel on the floor)", kFloorUniform},
    {"wrist_girth", "girth of the forearm above the wrist", kRadial},
    {"sex",
     "MakeHuman's male body against its female one (chest, breasts, waist, hips, shoulders, "
     "buttocks, limbs): 0 is the population's mix, the model's female and male values the two "
     "sexes",
     kSexField},
}};

// A direction's β index by name, at compile time.
consteval int Beta(std::string_view name) {
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (name == kDirections[k].name) return k;
  }
  throw "unknown shape direction";
}

// The direction the template's centring uses in kCentringSlot instead.
constexpr int kCentringSlot = Beta("flank_height");
constexpr Direction kCentringDirection = {"neck_base_depth",
                                          "depth at the base of the neck (sagittal scaling about "
                                          "the neck axis): its width against its girth",
                                          kSagittal, 0.5};

constexpr double kRelative = 0.10;                    // β = 1: 10% of the local radius at the peak
constexpr double kBump = 0.02;                        // β = 1: a 2 cm bump at the peak
constexpr double kSlabFlat = 0.03, kSlabFall = 0.10;  // slab shifts (m)
constexpr double kCrotchSlabFall = 0.16;
constexpr double kWaistHalfWidth = 0.13;  // of stature, the waist's windows
// Every direction's offsets are smoothed over this length along the skin
// (body/displacement_smoothing.h): the skinning weights that gate them
// change from vertex to vertex, and the windows of neighbouring directions
// meet at different heights.
constexpr double kDirectionSmoothing = 0.06;  // m
// Offsets below kPrune (m per unit β) are dropped, those up to twice it
// faded in, so the smoothed fields' far tails cost no evaluation time and
// leave no step where they end.
constexpr double kPrune = 5e-5;

// 1 at 0, falling to 0 at ±half_width with its first three derivatives
// (cos⁴): no kink or step in the skin's curvature where a window ends. Half
// its peak at 0.36·half_width.
double Window(double s, double half_width) {
  if (std::abs(s) >= half_width) return 0;
  const double c = std::cos(0.5 * std::numbers::pi * s / half_width);
  return c * c * c * c;
}

// Pairs of directions whose fields both move a vertex by more than this at
// 1σ, over at least kPairSharedVertices vertices, are relaxed together too.
constexpr double kPairOverlap = 2e-3;  // m
constexpr int kPairSharedVertices = 20;

// Where a direction at one of its checked values (±kRelaxedSigmas σ; a
// sex-valued direction at its female and male values) creases the skin, its
// field is relaxed there (body/mesh_topology.h): the skin on both sides of
// the crease then moves together, so the crease keeps the rest body's shape
// at either sign. The sex first; every other direction then on the mix and
// on each sex's body (a deeper chest on a woman's breasts); then each pair of
// directions that move the same skin, at the four corners of their box (a
// shallower hip front with lower trochanters folds the groin where neither
// alone does), both fields relaxed where the pair creases.
void RelaxDirectionCreases(const BodyModel& model, Eigen::MatrixXd* dense) {
  const auto& rest = model.mesh.rest_vertices;
  const int n = model.num_vertices();
  const CreaseRelaxer relaxer(n, model.triangles, TorsoAndLimbTriangles(model),
                              kDirectionCreaseRelaxDegrees);
  std::vector<std::vector<Eigen::Vector3d>> fields(kNumShapeOffsets,
                                                   std::vector<Eigen::Vector3d>(n));
  for (int k = 0; k < kNumShapeOffsets; ++k)
    for (int i = 0; i < n; ++i) fields[k][i] = dense->block<3, 1>(3 * i, k);
  const int sex = model.SexDirection();
  const std::vector<Eigen::Vector3d> no_sex(n, Eigen::Vector3d::Zero());
  const std::vector<Eigen::Vector3d>* sex_field = &no_sex;
  auto checked_values = [&](int k) {
    const ShapeParameter& p = model.beta[k];
    return p.HasSexValues() ? std::array{p.female, p.male}
                            : std::array{-kRelaxedSigmas * p.sigma, kRelaxedSigmas * p.sigma};
  };
  // Relaxes the fields `ks` until no corner of their checked values, on any
  // of the bases, creases the skin.
  std::vector<Eigen::Vector3d> body(n);
  std::vector<int> region;
  auto relax = [&](const std::vector<int>& ks) {
    std::vector<double> bases = {0};
    if (sex >= 0 && std::ranges::find(ks, sex) == ks.end())
      bases = {0, model.beta[sex].female, model.beta[sex].male};
    const int corners = 1 << ks.size();
    constexpr int kMaxRounds = 100;
    for (int round = 0; round < kMaxRounds; ++round) {
      region.clear();
      bool sharp = false;
      for (double base : bases) {
        for (int corner = 0; corner < corners; ++corner) {
          for (int i = 0; i < n; ++i) body[i] = rest[i] + base * (*sex_field)[i];
          for (size_t j = 0; j < ks.size(); ++j) {
            const double value = checked_values(ks[j])[(corner >> j) & 1];
            for (int i = 0; i < n; ++i) body[i] += value * fields[ks[j]][i];
          }
          sharp |= relaxer.AddSharpRegion(body, 2 + round / 4, &region);
        }
      }
      if (!sharp) return;
      for (int k : ks) relaxer.Relax(&fields[k], region, 6);
    }
  };
  if (sex >= 0) {
    relax({sex});
    sex_field = &fields[sex];
  }
  for (int k = 0; k < kNumShapeOffsets; ++k)
    if (k != sex) relax({k});
  std::vector<std::vector<bool>> moves(kNumShapeOffsets, std::vector<bool>(n));
  for (int k = 0; k < kNumShapeOffsets; ++k)
    for (int i = 0; i < n; ++i)
      moves[k][i] = model.beta[k].sigma * fields[k][i].norm() > kPairOverlap;
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    for (int l = k + 1; l < kNumShapeOffsets; ++l) {
      if (k == sex || l == sex) continue;
      int shared = 0;
      for (int i = 0; i < n; ++i) shared += moves[k][i] && moves[l][i];
      if (shared >= kPairSharedVertices) relax({k, l});
    }
  }
  for (int k = 0; k < kNumShapeOffsets; ++k)
    for (int i = 0; i < n; ++i) dense->block<3, 1>(3 * i, k) = fields[k][i];
}

}  // namespace

std::array<ShapeParameter, kNumBoneScales> AlphaParameterTable() {
  return {{{"overall", "scales every bone (stature)", 0},
           {"torso", "spine, neck base and hip offsets (trunk length)", 0},
           {"neck_head", "neck and head length", 0},
           {"shoulder_width", "clavicles and shoulder offsets", 0},
           {"upper_arm", "shoulder to elbow", 0},
           {"forearm", "elbow to wrist and the hand", 0},
           {"thigh", "hip to knee", 0},
           {"shin", "knee to ankle and the foot", 0}}};
}

std::array<ShapeParameter, kNumShapeOffsets> BetaParameterTable(ShapeDirections which) {
  std::array<ShapeParameter, kNumShapeOffsets> t;
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    const Direction& d = which == ShapeDirections::kCentring && k == kCentringSlot
                             ? kCentringDirection
                             : kDirections[k];
    t[k] = {d.name, d.description, d.sigma};
  }
  return t;
}

void SetSexValues(BodyModel* model, double male_share) {
  ShapeParameter& p = model->beta[Beta("sex")];
  p.sigma = std::sqrt(male_share * (1 - male_share));
  p.female = -male_share;
  p.male = 1 - male_share;
}

ShapeBasis BuildShapeBasis(const BodyModel& model, const std::vector<Eigen::Vector3d>& sex_field,
                           ShapeDirections which) {
  D3P_REQUIRE(which == ShapeDirections::kCentring ||
              static_cast<int>(sex_field.size()) == model.num_vertices())
      << "the sex direction needs a field of " << model.num_vertices() << " offsets, got "
      << sex_field.size();
  const Skeleton& skeleton = Skeleton::Default();
  const auto& v = model.mesh.rest_vertices;
  const int n = model.num_vertices();
  auto joint = [&](const std::string& name) {
    const int j = skeleton.FindJoint(name);
    D3P_CHECK(j >= 0) << name;
    return model.rest.joint_positions[j];
  };
  auto landmark = [&](const char* name) { return v[model.LandmarkVertex(name)]; };
  // Skinning weight of vertex i on joints whose names contain any of `parts`.
  auto weight_on = [&](int i, std::initializer_list<const char*> parts) {
    double w = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const int j = model.mesh.influence_joints[i][k];
      if (j < 0) continue;
      for (const char* p : parts) {
        if (skeleton.joint(j).name.find(p) != std::string::npos) {
          w += model.mesh.influence_weights[i][k];
          break;
        }
      }
    }
    return w;
  };
  const double stature = [&] {
    double top = -1e300;
    for (const auto& p : v) top = std::max(top, p.z());
    return top;
  }();
  // The trunk's vertical axis: x of the torso section centre ≈ between the hip joints and
  // shoulders.
  const double trunk_x = 0.5 * (joint("pelvis").x() + joint("spine_upper").x());
  const double z_bust = landmark("bust_point").z(), z_navel = landmark("omphalion").z();
  const double z_hip = joint("left_hip").z();
  const double z_acromion = landmark("left_acromion").z();
  const double z_crotch = landmark("crotch").z();
  const double z_tenth_rib = AnsurMeanHeightRatio("tenthribheight") * stature,
               z_iliac = AnsurMeanHeightRatio("iliocristaleheight") * stature;
  const double h = stature;

  // The trunk section's extents from its axis (front, back, side), in 1 cm
  // height bins, each the largest over its neighbours.
  struct Extent {
    double front = 1e-3, back = 1e-3, side = 1e-3;
  };
  constexpr double kBin = 0.01;
  const int bins = static_cast<int>(stature / kBin) + 2;
  std::vector<Extent> extents(bins);
  auto bin_of = [&](double z) { return std::clamp(static_cast<int>(z / kBin), 0, bins - 1); };
  for (int i = 0; i < n; ++i) {
    if ((1 - weight_on(i, {"shoulder", "elbow", "forearm", "wrist", "hand", "neck", "head"})) < 0.5)
      continue;
    Extent& e = extents[bin_of(v[i].z())];
    e.front = std::max(e.front, v[i].x() - trunk_x);
    e.back = std::max(e.back, trunk_x - v[i].x());
    e.side = std::max(e.side, std::abs(v[i].y()));
  }
  std::vector<Extent> smoothed = extents;
  for (int b = 1; b + 1 < bins; ++b) {
    for (int d : {-1, 1}) {
      smoothed[b].front = std::max(smoothed[b].front, extents[b + d].front);
      smoothed[b].back = std::max(smoothed[b].back, extents[b + d].back);
      smoothed[b].side = std::max(smoothed[b].side, extents[b + d].side);
    }
  }
  // Linear between bin centres: a step from bin to bin would put a crease
  // into the corner directions every centimetre.
  auto extent_at = [&](double z) {
    const double f = std::clamp(z / kBin - 0.5, 0.0, bins - 1.0);
    const int b0 = std::min(static_cast<int>(f), bins - 2);
    const double t = f - b0;
    const Extent &a = smoothed[b0], &c = smoothed[b0 + 1];
    return Extent{(1 - t) * a.front + t * c.front, (1 - t) * a.back + t * c.back,
                  (1 - t) * a.side + t * c.side};
  };

  // The last column: kCentringDirection.
  constexpr int kCentringColumn = kNumShapeOffsets;
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(3 * n, kNumShapeOffsets + 1);
  auto add = [&](int k, int i, const Eigen::Vector3d& d) { dense.block<3, 1>(3 * i, k) += d; };

  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = v[i];
    const double not_arm = 1 - weight_on(i, {"shoulder", "elbow", "forearm", "wrist", "hand"});
    const double trunk = not_arm * (1 - weight_on(i, {"neck", "head"}));
    const Eigen::Vector3d trunk_radial(p.x() - trunk_x, p.y(), 0);
    // Trunk scalings at a height, about the trunk axis.
    // `plateau` m of full effect above z0 (the chest's: up to the shoulders,
    // so a narrower or deeper chest is a narrower or deeper rib cage, not a
    // band with a shelf above it).
    auto trunk_scale = [&](int k, double z0, double half, Offset o, double plateau = 0,
                           double gate = 1) {
      const double above = std::clamp(p.z() - z0, 0.0, plateau);
      const double w = gate * trunk * Window(p.z() - z0 - above, half) * kRelative;
      if (w == 0) return;
      if (o == kLateral) add(k, i, w * Eigen::Vector3d(0, trunk_radial.y(), 0));
      if (o == kSagittal) add(k, i, w * Eigen::Vector3d(trunk_radial.x(), 0, 0));
      if (o == kRadial) add(k, i, w * trunk_radial);
    };
    trunk_scale(Beta("chest_breadth"), z_bust, 0.07 * h, kLateral, z_acromion - z_bust);
    trunk_scale(Beta("chest_depth"), z_bust, 0.07 * h, kSagittal, z_acromion - z_bust);
    // Real trunk sections are boxier than the template's: a radial push
    // that vanishes at the section's front, back and side extremes (the
    // calipers' points, which sit off the midline at the bust and buttocks)
    // moves the tape's girth but not the breadth or depth.
    auto trunk_corners = [&](int k, double z0, double half) {
      // Nothing at the crotch, full 12 cm above it: the corners' push where
      // the legs part would press the buttocks' cleft.
      const double above_crotch = std::clamp((p.z() - z_crotch) / 0.12, 0.0, 1.0);
      const double w = trunk * Window(p.z() - z0, half) * above_crotch * above_crotch;
      if (w == 0) return;
      const Extent e = extent_at(p.z());
      const double s =
          trunk_radial.x() > 0 ? trunk_radial.x() / e.front : -trunk_radial.x() / e.back;
      const double t = std::abs(trunk_radial.y()) / e.side;
      // 1 on the diagonal of the section's bounding box, 0 at its extremes
      // and on the axis (the crotch and armpits, where the legs and arms
      // meet the trunk, must not tear).
      const double corner =
          std::max(0.0, 1 - s * s) * std::max(0.0, 1 - t * t) * std::min(1.0, s * s + t * t);
      add(k, i, w * kRelative * 4 * corner * trunk_radial);
    };
    trunk_corners(Beta("chest_corners"), z_bust, 0.07 * h);
    trunk_corners(Beta("hip_corners"), landmark("buttock_point").z(), 0.08 * h);
    // The belly's and waist's over most of the trunk between the bust and
    // the crotch (half at 8 cm from the navel): a narrower window made a
    // bulge at the navel with a crease across the trunk above and below.
    trunk_scale(Beta("waist_breadth"), z_navel, kWaistHalfWidth * h, kLateral);
    trunk_scale(Beta("waist_depth"), z_navel, kWaistHalfWidth * h, kSagittal);
    // Not the cleft between the buttocks: scaled toward the midline, its
    // two sides would press together.
    const double cleft =
        p.x() < trunk_x ? std::clamp((std::abs(p.y()) - 0.02) / 0.06, 0.0, 1.0) : 1.0;
    trunk_scale(Beta("hip_breadth"), z_hip, 0.08 * h, kLateral, 0, cleft);
    // The front only: scaled about the axis, the back's buttocks would press
    // the cleft between them (the buttocks' bump shapes the back).
    trunk_scale(Beta("hip_depth"), z_hip, 0.08 * h, kSagittal, 0,
                std::clamp((p.x() - trunk_x) / 0.04 + 0.5, 0.0, 1.0));
    // Bumps: Gaussian around points, on the front or back half only.
    auto bump = [&](int k, const Eigen::Vector3d& centre, double sigma, const Eigen::Vector3d& dir,
                    double side_weight) {
      const double r2 = (p - centre).squaredNorm();
      const double w = side_weight * std::exp(-0.5 * r2 / (sigma * sigma));
      if (w > 1e-4) add(k, i, kBump * w * dir);
    };
    const double back = trunk * std::clamp((trunk_x - p.x()) / 0.04, 0.0, 1.0);
    Eigen::Vector3d bust_l = landmark("bust_point");
    bust_l.y() = std::abs(bust_l.y());
    const Eigen::Vector3d bust_r(bust_l.x(), -bust_l.y(), bust_l.z());
    // Slab shifts: the skin of the trunk and thighs slides up or down within
    // a band of heights (a cos⁴ window), the skeleton stays. The landmark at
    // the band's centre moves relative to the bones, as real landmarks do
    // from person to person (the survey's heights vary more independently
    // than bone lengths allow); all but the crotch's then slide along the
    // skin (below, after the smoothing).
    const double trunk_or_thigh =
        not_arm * (1 - weight_on(i, {"neck", "head", "knee", "ankle", "toe"}));
    // Flat within 3 cm of the landmark (the skin there moves as one), then
    // fading over 10 cm (the crotch's over 16): at 4σ the steepest slope
    // is about 0.8, so no fold.
    auto slab = [&](int k, double z0, double sign, double flat = kSlabFlat, double gate = 1.0,
                    double fall = kSlabFall) {
      const double s = std::abs(p.z() - z0);
      const double w = gate * trunk_or_thigh * (s < flat ? 1.0 : Window(s - flat, fall));
      if (w > 0) add(k, i, kBump * sign * w * Eigen::Vector3d::UnitZ());
    };
    slab(Beta("bust_height"), z_bust, 1);
    // The crotch's over a longer fall: its skin slides along the buttocks' cleft.
    slab(Beta("crotch_depth"), z_crotch, -1, kSlabFlat, 1.0, kCrotchSlabFall);
    slab(Beta("trochanter_height"), landmark("left_trochanterion").z(), 1);
    // The flanks' skin alone, flat over the band from the iliac crest to the
    // tenth rib (at the survey's mean height ratios) and 1 cm beyond: those
    // two are palpated on bone at the side, and their heights vary against
    // the navel, the trochanter and each other more than the midline's skin
    // shows. Nothing within 6 cm of the midline moves; from there the shift
    // grows to its full size 14 cm out.
    slab(Beta("flank_height"), 0.5 * (z_tenth_rib + z_iliac), 1,
         0.5 * (z_tenth_rib - z_iliac) + 0.01,
         std::clamp((std::abs(p.y()) - 0.06) / 0.08, 0.0, 1.0));
    // The shoulder tips: outward, fading toward the neck and down the arm.
    for (const char* side : {"left_acromion", "right_acromion"}) {
      const Eigen::Vector3d a = landmark(side);
      bump(Beta("acromion_breadth"), a, 0.05, Eigen::Vector3d(0, a.y() > 0 ? 1 : -1, 0),
           1 - weight_on(i, {"neck", "head", "elbow", "forearm", "wrist", "hand"}));
    }
    // Both buttocks and the cleft between them as one: flat across the
    // midline out to the buttock points, so the cleft does not deepen.
    {
      const Eigen::Vector3d butt = landmark("buttock_point");
      const double out = std::max(0.0, std::abs(p.y()) - std::abs(butt.y()));
      const double r2 = out * out + std::pow(p.z() - butt.z(), 2) + std::pow(p.x() - butt.x(), 2);
      const double w = back * std::exp(-0.5 * r2 / (0.06 * 0.06));
      if (w > 1e-4) add(Beta("buttocks"), i, -kBump * w * Eigen::Vector3d::UnitX());
    }
    const Eigen::Vector3d blade_l(trunk_x - 0.08, 0.08, joint("spine_upper").z() + 0.06),
        blade_r(blade_l.x(), -blade_l.y(), blade_l.z());
    bump(Beta("upper_back"), blade_l, 0.07, -Eigen::Vector3d::UnitX(), back);
    bump(Beta("upper_back"), blade_r, 0.07, -Eigen::Vector3d::UnitX(), back);
    // Shoulder tops: up, strongest over the acromion, fading toward the neck.
    for (const char* side : {"left_acromion", "right_acromion"}) {
      const Eigen::Vector3d a = landmark(side);
      const double w = std::exp(-0.5 * (p - a).squaredNorm() / (0.06 * 0.06)) *
                       (1 - weight_on(i, {"elbow", "forearm", "wrist", "hand"}));
      if (w > 1e-4) add(Beta("shoulder_slope"), i, kBump * w * Eigen::Vector3d::UnitZ());
    }
    // Limb girths: radial about a bone, windowed along it (t = 0 at the
    // joint, 1 at the child), on the limb's vertices only.
    auto limb = [&](int k, const char* from, const char* to, double t0, double half,
                    std::initializer_list<const char*> parts) {
      const double region = weight_on(i, parts);
      if (region == 0) return;
      for (const char* side : {"left_", "right_"}) {
        const Eigen::Vector3d a = joint(std::string(side) + from),
                              b = joint(std::string(side) + to);
        const Eigen::Vector3d d = b - a;
        const double t = d.dot(p - a) / d.squaredNorm();
        const Eigen::Vector3d radial = p - (a + t * d);
        if ((side[0] == 'l') != (p.y() > 0)) continue;
        // Near the midline the two thighs' radial pushes point at each
        // other: fading them there keeps the crotch from tearing.
        const double midline =
            k == Beta("thigh_girth") ? std::clamp(std::abs(p.y()) / 0.04, 0.0, 1.0) : 1.0;
        const double w = region * Window(t - t0, half) * kRelative * midline;
        if (w <= 0) continue;
        Eigen::Vector3d push = radial;
        // Nor may the inner thighs swell toward each other just below the
        // crotch: that presses the skin between them and the buttocks into
        // a crease. The inward push grows back over 12 cm below it.
        if (k == Beta("thigh_girth") && push.y() * p.y() < 0) {
          const double below = std::clamp((z_crotch - p.z()) / 0.12, 0.0, 1.0);
          push.y() *= below * below;
        }
        add(k, i, w * push);
      }
    };
    limb(Beta("deltoid"), "shoulder", "elbow", 0.1, 0.35, {"shoulder", "clavicle"});
    limb(Beta("upper_arm_girth"), "shoulder", "elbow", 0.5, 0.45, {"shoulder", "elbow"});
    limb(Beta("thigh_girth"), "hip", "knee", 0.15, 0.4, {"hip", "pelvis"});
    limb(Beta("lower_thigh_girth"), "hip", "knee", 0.75, 0.3, {"hip", "knee"});
    limb(Beta("calf_girth"), "knee", "ankle", 0.35, 0.35, {"knee"});
    limb(Beta("ankle_girth"), "knee", "ankle", 0.9, 0.2, {"knee", "ankle"});
    limb(Beta("wrist_girth"), "elbow", "wrist", 0.85, 0.35, {"elbow", "forearm", "wrist"});
    // Neck: radial about the neck axis (neck joint → head top), at two heights.
    {
      const Eigen::Vector3d a = joint("neck"), b = joint("head_top");
      const Eigen::Vector3d d = b - a;
      const double t = d.dot(p - a) / d.squaredNorm();
      const Eigen::Vector3d radial = p - (a + t * d);
      const double neck = not_arm * (1 - weight_on(i, {"clavicle"}));
      add(Beta("neck_girth"), i, neck * Window(t - 0.2, 0.2) * kRelative * radial);
      const double base = not_arm * Window(t - 0.0, 0.15) * kRelative;
      add(Beta("neck_base_girth"), i, base * radial);
      // Its depth alone: with the girth, the neck base's width, so the side
      // of the neck (where the shoulder length starts) moves in or out.
      add(kCentringColumn, i, base * Eigen::Vector3d(radial.x(), 0, 0));
      // Head: uniform about a centre 62% up the neck-to-top axis, above the chin.
      const Eigen::Vector3d centre = a + 0.62 * d;
      const double head = weight_on(i, {"neck"}) * std::clamp((t - 0.25) / 0.15, 0.0, 1.0);
      add(Beta("head_size"), i, head * kRelative * (p - centre));
    }
    for (const char* side : {"left_", "right_"}) {
      if ((side[0] == 'l') != (p.y() > 0)) continue;
      const Eigen::Vector3d ankle = joint(std::string(side) + "ankle");
      const Eigen::Vector3d heel(ankle.x(), ankle.y(), 0);
      add(Beta("foot_size"), i, weight_on(i, {"ankle", "toe"}) * kRelative * (p - heel));
    }
  }
  if (which == ShapeDirections::kShapes) {
    // The trunk and thighs' share of it: the limbs' and head's lengths are
    // the bone scalings' (their joints move with them), their girths the
    // limb directions'.
    for (int i = 0; i < n; ++i) {
      const double gate = (1 - weight_on(i, {"shoulder", "elbow", "forearm", "wrist", "hand"})) *
                          (1 - weight_on(i, {"neck", "head", "knee", "ankle", "toe"}));
      dense.block<3, 1>(3 * i, Beta("sex")) = gate * sex_field[i];
    }
  }
  // The geometric directions and the centring's stand-in; MakeHuman's sex
  // field is smooth already (model_build/template_body.h).
  constexpr int kGeometric = Beta("sex") + 1;
  Eigen::MatrixXd geometric(3 * n, kGeometric + 1);
  geometric << dense.leftCols(kGeometric), dense.col(kCentringColumn);
  DisplacementSmoother(v, model.triangles, kDirectionSmoothing).Smooth(&geometric);
  dense.leftCols(kGeometric) = geometric.leftCols(kGeometric);
  // The landmark heights' slabs slide the skin along the body instead of
  // lifting it: lifted, the bust's or the belly's curve moved up with its
  // landmark and left a shelf where the slab's flat band ended. Only the
  // crotch's is a change of shape (a lower crotch), and keeps its lift.
  const std::vector<Eigen::Vector3d> normals = VertexNormals(v, model.triangles);
  for (int k : {Beta("bust_height"), Beta("trochanter_height"), Beta("flank_height")}) {
    for (int i = 0; i < n; ++i) {
      auto d = dense.block<3, 1>(3 * i, k);
      d -= d.dot(normals[i]) * normals[i];
    }
  }
  dense.col(kCentringColumn) = geometric.col(kGeometric);
  if (which == ShapeDirections::kCentring) dense.col(kCentringSlot) = dense.col(kCentringColumn);
  if (which == ShapeDirections::kShapes) RelaxDirectionCreases(model, &dense);
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    for (int i = 0; i < n; ++i) {
      auto d = dense.block<3, 1>(3 * i, k);
      d *= std::clamp(d.norm() / kPrune - 1, 0.0, 1.0);
    }
  }
  return ShapeBasis::FromDense(dense.leftCols(kNumShapeOffsets), 0);
}

}  // namespace d3p
