#include "model_build/shape_space.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <vector>

#include "body/mesh_topology.h"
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
  kFloorUniform
};

struct Direction {
  const char* name;
  const char* description;
  Offset offset;
  double sigma =
      1;  // 1σ in its own units where no survey column gives one (SetShapeSigmasFromAnsur)
};

// The 26 directions, in β order.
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
    {"hip_depth", "depth at the hip joints (sagittal scaling)", kSagittal},
    {"buttocks", "backward bump at both buttocks", kBumpBackward},
    {"upper_back", "backward bump over the shoulder blades", kBumpBackward},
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
constexpr double kSlabFlat = 0.03, kSlabFall = 0.08;  // slab shifts (m)
constexpr int kSmoothingSteps = 10;  // of the trunk directions' offsets over the mesh
// chest and waist breadth and depth, chest corners, hip breadth and depth, hip corners
constexpr int kSmoothed[] = {Beta("chest_breadth"), Beta("chest_depth"), Beta("chest_corners"),
                             Beta("waist_breadth"), Beta("waist_depth"), Beta("hip_breadth"),
                             Beta("hip_depth"),     Beta("hip_corners")};

// Raised cosine: 1 at 0, 0 beyond ±half_width.
double Window(double s, double half_width) {
  if (std::abs(s) >= half_width) return 0;
  return 0.5 * (1 + std::cos(std::numbers::pi * s / half_width));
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

ShapeBasis BuildShapeBasis(const BodyModel& model, ShapeDirections which) {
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
    auto trunk_scale = [&](int k, double z0, double half, Offset o) {
      const double w = trunk * Window(p.z() - z0, half) * kRelative;
      if (w == 0) return;
      if (o == kLateral) add(k, i, w * Eigen::Vector3d(0, trunk_radial.y(), 0));
      if (o == kSagittal) add(k, i, w * Eigen::Vector3d(trunk_radial.x(), 0, 0));
      if (o == kRadial) add(k, i, w * trunk_radial);
    };
    trunk_scale(Beta("chest_breadth"), z_bust, 0.07 * h, kLateral);
    trunk_scale(Beta("chest_depth"), z_bust, 0.07 * h, kSagittal);
    // Real trunk sections are boxier than the template's: a radial push
    // that vanishes at the section's front, back and side extremes (the
    // calipers' points, which sit off the midline at the bust and buttocks)
    // moves the tape's girth but not the breadth or depth.
    auto trunk_corners = [&](int k, double z0, double half) {
      const double w = trunk * Window(p.z() - z0, half);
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
    trunk_scale(Beta("waist_breadth"), z_navel, 0.09 * h, kLateral);
    trunk_scale(Beta("waist_depth"), z_navel, 0.09 * h, kSagittal);
    trunk_scale(Beta("hip_breadth"), z_hip, 0.08 * h, kLateral);
    trunk_scale(Beta("hip_depth"), z_hip, 0.08 * h, kSagittal);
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
    // a band of heights (raised cosine), the skeleton stays. The landmark at
    // the band's centre moves relative to the bones, as real landmarks do
    // from person to person (the survey's heights vary more independently
    // than bone lengths allow), while every horizontal section keeps its
    // shape, so a measuring plane through the landmark cuts the same skin.
    const double trunk_or_thigh =
        not_arm * (1 - weight_on(i, {"neck", "head", "knee", "ankle", "toe"}));
    // Flat within 3 cm of the landmark (the skin there moves as one), then
    // fading over 8 cm: at 4σ the steepest slope is 0.8, so no fold.
    auto slab = [&](int k, double z0, double sign, double flat = kSlabFlat, double gate = 1.0) {
      const double s = std::abs(p.z() - z0);
      const double w = gate * trunk_or_thigh * (s < flat ? 1.0 : Window(s - flat, kSlabFall));
      if (w > 0) add(k, i, kBump * sign * w * Eigen::Vector3d::UnitZ());
    };
    slab(Beta("bust_height"), z_bust, 1);
    slab(Beta("crotch_depth"), landmark("crotch").z(), -1);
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
    Eigen::Vector3d butt_l = landmark("buttock_point");
    butt_l.y() = std::abs(butt_l.y());
    const Eigen::Vector3d butt_r(butt_l.x(), -butt_l.y(), butt_l.z());
    bump(Beta("buttocks"), butt_l, 0.06, -Eigen::Vector3d::UnitX(), back);
    bump(Beta("buttocks"), butt_r, 0.06, -Eigen::Vector3d::UnitX(), back);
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
        if (w > 0) add(k, i, w * radial);
      }
    };
    limb(Beta("deltoid"), "shoulder", "elbow", 0.1, 0.35, {"shoulder", "clavicle"});
    limb(Beta("upper_arm_girth"), "shoulder", "elbow", 0.5, 0.45, {"shoulder", "elbow"});
    limb(Beta("thigh_girth"), "hip", "knee", 0.15, 0.4, {"hip", "pelvis"});
    limb(Beta("lower_thigh_girth"), "hip", "knee", 0.75, 0.3, {"hip", "knee"});
    limb(Beta("calf_girth"), "knee", "ankle", 0.35, 0.35, {"knee"});
    limb(Beta("ankle_girth"), "knee", "ankle", 0.9, 0.2, {"knee", "ankle"});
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
      // Head: uniform about a centre 60% up the neck-to-top axis, above the chin.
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
  // The trunk scalings' and corners' offsets, smoothed over the mesh: the
  // skinning weights that gate them (MakeHuman's, averaged and pruned to
  // four at the subdivision's quad centres) differ from vertex to neighbour
  // vertex, and at large values that roughness showed as creases and
  // stripes across the chest. Jacobi steps of x ← ½x + ½·(mean of the
  // 1-ring): about 3 cm of smoothing, against windows of 20–30 cm. Only the
  // trunk's: smoothing the others costs fit accuracy and folds the head
  // (docs/body_model.md).
  const std::vector<std::vector<int>> ring = VertexRings(n, model.triangles);
  for (int k : kSmoothed) {
    Eigen::VectorXd column = dense.col(k), next(column.size());
    for (int step = 0; step < kSmoothingSteps; ++step) {
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (int j : ring[i]) mean += column.segment<3>(3 * j);
        next.segment<3>(3 * i) =
            0.5 * column.segment<3>(3 * i) + (0.5 / static_cast<double>(ring[i].size())) * mean;
      }
      column.swap(next);
    }
    dense.col(k) = column;
  }
  if (which == ShapeDirections::kCentring) dense.col(kCentringSlot) = dense.col(kCentringColumn);
  return ShapeBasis::FromDense(dense.leftCols(kNumShapeOffsets), 1e-7);
}

}  // namespace d3p
