// Surface checks and displacement smoothing on synthetic meshes with known
// answers: prisms whose sections are circles and squares, a tent folded to
// a known angle, waves on a flat grid.

#include "body/surface_quality.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "body/displacement_smoothing.h"
#include "body/mesh_topology.h"
#include "tests/default_model_for_tests.h"

namespace d3p {
namespace {

constexpr double kPi = std::numbers::pi;

// A closed prism: `outline` (counter-clockwise) extruded from z = 0 to
// `height` in `rings` steps, ends capped by a centre vertex.
struct Prism {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> triangles;
};
Prism Extrude(const std::vector<Eigen::Vector2d>& outline, double height, int rings) {
  Prism p;
  const int n = static_cast<int>(outline.size());
  for (int r = 0; r <= rings; ++r) {
    for (const auto& q : outline) p.v.emplace_back(q.x(), q.y(), height * r / rings);
  }
  for (int r = 0; r < rings; ++r) {
    for (int i = 0; i < n; ++i) {
      const int a = r * n + i, b = r * n + (i + 1) % n, c = a + n, d = b + n;
      p.triangles.push_back({a, b, d});
      p.triangles.push_back({a, d, c});
    }
  }
  const int bottom = static_cast<int>(p.v.size());
  p.v.emplace_back(0, 0, 0);
  const int top = static_cast<int>(p.v.size());
  p.v.emplace_back(0, 0, height);
  for (int i = 0; i < n; ++i) {
    p.triangles.push_back({bottom, (i + 1) % n, i});
    p.triangles.push_back({top, rings * n + i, rings * n + (i + 1) % n});
  }
  return p;
}

std::vector<Eigen::Vector2d> Circle(double radius, int points) {
  std::vector<Eigen::Vector2d> c;
  for (int i = 0; i < points; ++i)
    c.emplace_back(radius * std::cos(2 * kPi * i / points),
                   radius * std::sin(2 * kPi * i / points));
  return c;
}

std::vector<Eigen::Vector2d> Square(double side, int per_side) {
  std::vector<Eigen::Vector2d> s;
  const Eigen::Vector2d corners[4] = {
      {-side / 2, -side / 2}, {side / 2, -side / 2}, {side / 2, side / 2}, {-side / 2, side / 2}};
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < per_side; ++i)
      s.push_back(corners[k] + (corners[(k + 1) % 4] - corners[k]) * i / per_side);
  }
  return s;
}

TEST(SectionTurn, ACircleTurnsByItsArcOverItsRadius) {
  // A 12 cm round trunk turns 0.03 / 0.12 rad = 14.3° in 3 cm of outline.
  const Prism p = Extrude(Circle(0.12, 400), 0.2, 4);
  const std::vector<bool> all(p.triangles.size(), true);
  EXPECT_NEAR(SharpestSectionTurn(p.v, p.triangles, all, 0.1, 0.03), 0.03 / 0.12 * 180 / kPi, 0.5);
}

TEST(SectionTurn, ASquareTurnsAQuarterAtItsCorners) {
  const Prism p = Extrude(Square(0.3, 30), 0.2, 4);
  const std::vector<bool> all(p.triangles.size(), true);
  EXPECT_NEAR(SharpestSectionTurn(p.v, p.triangles, all, 0.1, 0.03), 90, 1e-6);
  // Only the included triangles: half the prism's wall is an open piece
  // whose sharpest 3 cm still hold a corner.
  std::vector<bool> half(p.triangles.size(), false);
  for (size_t t = 0; t < p.triangles.size(); ++t) {
    double y = 0;
    for (int i : p.triangles[t]) y += p.v[i].y();
    half[t] = y > 0;
  }
  EXPECT_NEAR(SharpestSectionTurn(p.v, p.triangles, half, 0.1, 0.03), 90, 1e-6);
  // No section above the prism.
  EXPECT_EQ(SharpestSectionTurn(p.v, p.triangles, all, 0.5, 0.03), 0);
}

// A body model made of a mesh: every triangle in the torso chart.
BodyModel TorsoOnly(const Prism& p) {
  BodyModel m;
  m.triangles = p.triangles;
  m.triangle_charts.assign(p.triangles.size(), kChartTorsoFront);
  return m;
}

TEST(SurfaceQuality, DihedralsOfAPrism) {
  // A square prism's wall edges: 0° along the faces, 90° at the four
  // corners; the caps meet the wall at 90° too.
  const Prism p = Extrude(Square(0.3, 10), 0.2, 4);
  const SurfaceQuality q = MeasureSurfaceQuality(TorsoOnly(p), p.v);
  EXPECT_NEAR(q.torso_and_limbs.max_degrees, 90, 1e-6);
  EXPECT_EQ(q.torso_and_limbs.folded, 0);
  EXPECT_EQ(q.groups[static_cast<int>(ChartGroup::kTorso)].edges, q.torso_and_limbs.edges);
  // Its sections are squares at every level.
  for (double t : q.section_turn_degrees) EXPECT_NEAR(t, 90, 1e-6);
  std::string why;
  EXPECT_TRUE(q.Meets(
      {.max_dihedral_degrees = 91, .dihedral_p999_degrees = 91, .max_section_turn_degrees = 91},
      &why))
      << why;
  EXPECT_FALSE(q.Meets(SurfaceAims{}, &why));
  EXPECT_NE(why.find("99.9th"), std::string::npos) << why;
}

// A flat square grid of `n`×`n` vertices `h` apart, two triangles per cell.
Prism FlatGrid(int n, double h) {
  Prism g;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) g.v.emplace_back(i * h, j * h, 0);
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      g.triangles.push_back({a, a + 1, a + n + 1});
      g.triangles.push_back({a, a + n + 1, a + n});
    }
  }
  return g;
}

TEST(SurfaceQuality, AFoldIsCountedWhereItIs) {
  // A flat sheet folded back along x = 10 cm by 160°: every edge on the
  // fold line has that dihedral, every other edge 0°.
  Prism g = FlatGrid(21, 0.01);
  const double fold = 160 * kPi / 180;
  for (auto& p : g.v) {
    if (p.x() <= 0.1) continue;
    const double d = p.x() - 0.1;
    p = Eigen::Vector3d(0.1 + d * std::cos(fold), p.y(), d * std::sin(fold));
  }
  const SurfaceQuality q = MeasureSurfaceQuality(TorsoOnly(g), g.v);
  EXPECT_NEAR(q.torso_and_limbs.max_degrees, 160, 1e-6);
  EXPECT_EQ(q.FoldedEdges(), 20);  // the fold line's 20 edges
  EXPECT_NEAR(q.torso_and_limbs.worst_edge_midpoint.x(), 0.1, 1e-9);
  std::string why;
  EXPECT_FALSE(q.Meets(SurfaceAims{}, &why));
  EXPECT_NE(why.find("folded"), std::string::npos) << why;
}

// The 20 cm sheet folded by `degrees` along x = 10 cm.
Prism FoldedSheet(double degrees) {
  Prism g = FlatGrid(21, 0.01);
  const double fold = degrees * kPi / 180;
  for (auto& p : g.v) {
    if (p.x() <= 0.1) continue;
    const double d = p.x() - 0.1;
    p = Eigen::Vector3d(0.1 + d * std::cos(fold), p.y(), d * std::sin(fold));
  }
  return g;
}

TEST(CreaseRelaxer, RoundsAFoldAndLeavesTheRestAlone) {
  Prism g = FoldedSheet(150);
  const std::vector<Eigen::Vector3d> folded = g.v;
  const CreaseRelaxer relaxer(static_cast<int>(g.v.size()), g.triangles,
                              std::vector<bool>(g.triangles.size(), true), 90);
  EXPECT_EQ(relaxer.CountSharp(g.v), 20);
  EXPECT_EQ(relaxer.RelaxVertices(&g.v), 0);
  const SurfaceQuality q = MeasureSurfaceQuality(TorsoOnly(g), g.v);
  EXPECT_LE(q.torso_and_limbs.max_degrees, 90);
  EXPECT_GT(q.torso_and_limbs.max_degrees, 30);  // rounded, not flattened
  // Only the fold's neighbourhood moved: the sheet's two far edges kept their places.
  const Prism unfolded = FlatGrid(21, 0.01);
  int far = 0;
  for (size_t i = 0; i < g.v.size(); ++i) {
    if (std::abs(unfolded.v[i].x() - 0.1) < 0.095) continue;
    EXPECT_EQ(g.v[i], folded[i]) << i;
    ++far;
  }
  EXPECT_EQ(far, 42);
  // A sheet with no crease is left exactly as it is.
  Prism flat = FoldedSheet(60);
  const std::vector<Eigen::Vector3d> before = flat.v;
  EXPECT_EQ(relaxer.RelaxVertices(&flat.v), 0);
  EXPECT_EQ(flat.v, before);
}

TEST(CreaseRelaxer, RelaxesADisplacementSoBothSidesOfACreaseMoveTogether) {
  // A displacement that moves one side of a flat sheet back over the other
  // and up folds it at 3 units; relaxed where the fold is, the sheet at
  // ±3 units stays within 90°.
  Prism g = FlatGrid(21, 0.01);
  const Eigen::Vector3d lift(-0.02, 0, 0.01);
  std::vector<Eigen::Vector3d> field(g.v.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < g.v.size(); ++i)
    if (g.v[i].x() > 0.1) field[i] = lift;
  const CreaseRelaxer relaxer(static_cast<int>(g.v.size()), g.triangles,
                              std::vector<bool>(g.triangles.size(), true), 90);
  auto at = [&](double value) {
    std::vector<Eigen::Vector3d> body(g.v.size());
    for (size_t i = 0; i < g.v.size(); ++i) body[i] = g.v[i] + value * field[i];
    return body;
  };
  EXPECT_GT(relaxer.CountSharp(at(3)), 0);
  for (int round = 0; round < 100; ++round) {
    std::vector<int> region;
    const bool plus = relaxer.AddSharpRegion(at(3), 2, &region);
    const bool minus = relaxer.AddSharpRegion(at(-3), 2, &region);
    if (!plus && !minus) break;
    relaxer.Relax(&field, region, 6);
  }
  EXPECT_EQ(relaxer.CountSharp(at(3)), 0);
  EXPECT_EQ(relaxer.CountSharp(at(-3)), 0);
  // Still a move of the one side: its far edge moves as before, the other's not at all.
  for (size_t i = 0; i < g.v.size(); ++i) {
    if (g.v[i].x() > 0.195) {
      EXPECT_EQ(field[i], lift) << i;
    }
    if (g.v[i].x() < 0.005) {
      EXPECT_EQ(field[i], Eigen::Vector3d::Zero()) << i;
    }
  }
}

TEST(DisplacementSmoother, KeepsBroadChangesAndHalvesItsWavelength) {
  const int n = 121;
  const double h = 0.005;  // 60 cm square, 5 mm spacing
  const Prism g = FlatGrid(n, h);
  const double length = 0.06;
  const DisplacementSmoother smoother(g.v, g.triangles, length);
  auto amplitude_after = [&](double wavelength) {
    std::vector<Eigen::Vector3d> field(g.v.size());
    for (size_t i = 0; i < g.v.size(); ++i)
      field[i] = Eigen::Vector3d(0, 0, std::sin(2 * kPi * g.v[i].x() / wavelength));
    const auto out = smoother.Smooth(field);
    // Measured in the middle, away from the grid's edges.
    double in = 0, got = 0;
    for (size_t i = 0; i < g.v.size(); ++i) {
      if (std::abs(g.v[i].x() - 0.3) > 0.1 || std::abs(g.v[i].y() - 0.3) > 0.1) continue;
      in += field[i].z() * field[i].z();
      got += out[i].z() * field[i].z();
    }
    return got / in;
  };
  EXPECT_NEAR(amplitude_after(length), 0.5, 0.08);
  EXPECT_GT(amplitude_after(4 * length), 0.98);
  EXPECT_LT(amplitude_after(length / 3), 0.05);
  // A constant shift passes unchanged; a tilt (a linear field) too, away
  // from the grid's edges (where a graph Laplacian sees one side only).
  std::vector<Eigen::Vector3d> linear(g.v.size());
  for (size_t i = 0; i < g.v.size(); ++i)
    linear[i] = Eigen::Vector3d(0.01, 0.02 * g.v[i].y(), 0.03 + 0.5 * g.v[i].x());
  const auto out = smoother.Smooth(linear);
  double worst = 0;
  for (size_t i = 0; i < g.v.size(); ++i) {
    EXPECT_NEAR(out[i].x(), 0.01, 1e-12);
    if (std::abs(g.v[i].x() - 0.3) < 0.15 && std::abs(g.v[i].y() - 0.3) < 0.15)
      worst = std::max(worst, (out[i] - linear[i]).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(DirectionSurfaces, EachParameterAloneAtItsValues) {
  const BodyModel* built = test::DefaultBodyModelForTests();
  if (!built) GTEST_SKIP() << "needs the default model, built from the shared data (absent)";
  BodyModel model = *built;
  // One direction given female and male values: shown at those, not at ±3σ.
  const int sexed = model.BetaIndex("head_size");
  model.beta[sexed].female = -0.5 * model.beta[sexed].sigma;
  model.beta[sexed].male = 0.25 * model.beta[sexed].sigma;
  const auto surfaces = MeasureDirectionSurfaces(model, 3);
  ASSERT_EQ(surfaces.size(), 2u * (kNumBoneScales + kNumShapeOffsets));
  const SurfaceQuality rest = MeasureSurfaceQuality(model, model.mesh.rest_vertices);
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const DirectionSurface& d = surfaces[i];
    const bool beta = i >= 2u * kNumBoneScales;
    EXPECT_EQ(d.is_shape_direction, beta);
    const bool is_sexed = beta && d.name == model.beta[sexed].name;
    const ShapeParameter* p = beta ? &model.beta[i / 2 - kNumBoneScales] : &model.alpha[i / 2];
    EXPECT_EQ(d.name, p->name);
    const double expected =
        p->HasSexValues() ? (i % 2 ? p->male : p->female) / p->sigma : (i % 2 ? 3.0 : -3.0);
    EXPECT_DOUBLE_EQ(d.sigmas, expected) << d.name;
    if (is_sexed) {
      EXPECT_DOUBLE_EQ(d.sigmas, i % 2 ? 0.25 : -0.5);
    }
    // The feet's and head's directions leave the torso's sections alone:
    // only their levels move, with the stature these change (by up to 2 cm).
    if (d.name == "foot_size" || is_sexed) {
      for (size_t l = 0; l < kSectionLevels.size(); ++l)
        EXPECT_NEAR(d.quality.section_turn_degrees[l], rest.section_turn_degrees[l], 5.0) << d.name;
    }
  }
  std::string why;
  const bool meet = ShapeDirectionsMeet(surfaces, SurfaceAims{}, &why);
  EXPECT_EQ(meet, why.empty());
  EXPECT_NE(DirectionSurfaceTable(surfaces).find("foot_size"), std::string::npos);
}

}  // namespace
}  // namespace d3p
