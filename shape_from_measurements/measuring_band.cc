#include "shape_from_measurements/measuring_band.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <unordered_map>

#include "body/section_geometry.h"
#include "core/error.h"

namespace d3p {
namespace {

// How a section's curve crosses a band cell: entering through slot s, with
// bit k of `below` set where corner k lies below the plane, it leaves through
// `slot`; `curve` is 1 for the second curve of a saddle quad (corners
// alternating), which the q0–q2 diagonal splits as the quad's two triangles
// would: slots 0–1 and 2–3. A triangle repeats corner 0, so its slot 3 is never cut.
struct CellExit {
  unsigned char slot, curve;
};
constexpr std::array<std::array<CellExit, 4>, 16> kCellExits = [] {
  std::array<std::array<CellExit, 4>, 16> table{};
  for (int below = 0; below < 16; ++below) {
    auto cut = [&](int k) { return (below >> k & 1) != (below >> ((k + 1) & 3) & 1); };
    const bool saddle = below == 0b0101 || below == 0b1010;
    for (int s = 0; s < 4; ++s) {
      table[below][s] = {static_cast<unsigned char>(s), 0};  // slot s not cut: never asked
      if (!cut(s)) continue;
      if (saddle) {
        table[below][s] = {static_cast<unsigned char>(s ^ 1), static_cast<unsigned char>(s >> 1)};
        continue;
      }
      for (int k = 0; k < 4; ++k) {
        if (k != s && cut(k)) table[below][s].slot = static_cast<unsigned char>(k);
      }
    }
  }
  return table;
}();

}  // namespace

MeasuringBand MakeMeasuringBand(const std::vector<std::array<int, 4>>& mesh_cells,
                                const std::vector<Eigen::Vector3d>& rest,
                                const std::vector<int>& band_cells, const Eigen::Vector3d& across) {
  // The cells in Morton order of their rest centroids (10 bits an axis over the band's box).
  auto centroid = [&](int c) {
    const auto& q = mesh_cells[c];
    return Eigen::Vector3d((rest[q[0]] + rest[q[1]] + rest[q[2]] + rest[q[3]]) / 4.0);
  };
  Eigen::Vector3d low = Eigen::Vector3d::Constant(1e300), high = -low;
  for (int c : band_cells) {
    low = low.cwiseMin(centroid(c));
    high = high.cwiseMax(centroid(c));
  }
  auto morton = [&](int c) {
    const Eigen::Vector3d f =
        (centroid(c) - low).cwiseQuotient((high - low).cwiseMax(1e-9)) * 1023.0;
    std::uint64_t code = 0;
    for (int bit = 9; bit >= 0; --bit) {
      for (int axis = 0; axis < 3; ++axis)
        code = code << 1 | ((static_cast<std::uint64_t>(f[axis]) >> bit) & 1);
    }
    return code;
  };
  std::vector<std::pair<std::uint64_t, int>> order;
  for (int c : band_cells) order.emplace_back(morton(c), c);
  std::sort(order.begin(), order.end());
  D3P_REQUIRE(order.size() < MeasuringBand::kNone) << "the model is too dense: a measuring band of "
                                                   << order.size() << " cells (at most 65,534)";

  MeasuringBand band;
  std::unordered_map<int, int> slot;  // mesh vertex → corner
  struct Edge {
    int a, b;                                    // as the mesh's lowest-numbered cell on it runs it
    int first_cell;                              // that cell (numbered as mesh_cells)
    int cells[2] = {-1, -1}, slots[2] = {0, 0};  // band cells on it, and its slot in each
  };
  std::vector<Edge> edges;
  std::map<std::pair<int, int>, int> edge_of_corners;  // corner pair (low, high) → edge
  auto corner = [&](int i) {
    const auto [it, added] = slot.emplace(i, static_cast<int>(band.vertices.size()));
    if (added) band.vertices.push_back(i);
    return it->second;
  };
  std::vector<std::array<int, 4>> cell_edges;  // −1: a triangle's repeated corner
  for (size_t t = 0; t < order.size(); ++t) {
    MeasuringBand::Cell cell{};
    for (int k = 0; k < 4; ++k) {
      cell.corners[k] = static_cast<std::uint16_t>(corner(mesh_cells[order[t].second][k]));
      cell.next[k] = MeasuringBand::kNone;
    }
    const std::uint16_t* c = cell.corners;
    std::array<int, 4> mine;
    for (int k = 0; k < 4; ++k) {
      const int from = c[k], to = c[(k + 1) % 4];
      mine[k] = -1;
      if (from == to) continue;
      const auto [it, added] = edge_of_corners.emplace(
          std::make_pair(std::min(from, to), std::max(from, to)), static_cast<int>(edges.size()));
      if (added) edges.push_back({from, to, order[t].second});
      Edge& edge = edges[it->second];
      const int side = edge.cells[0] < 0 ? 0 : 1;
      D3P_REQUIRE(edge.cells[side] < 0)
          << "mesh edge between vertices " << band.vertices[from] << " and " << band.vertices[to]
          << " has more than two faces";
      edge.cells[side] = static_cast<int>(t);
      edge.slots[side] = k;
      if (order[t].second < edge.first_cell) {
        edge.a = from;
        edge.b = to;
        edge.first_cell = order[t].second;
      }
      mine[k] = it->second;
    }
    band.cells.push_back(cell);
    cell_edges.push_back(mine);
  }
  D3P_REQUIRE(band.vertices.size() < MeasuringBand::kNone)
      << "the model is too dense: a measuring band of " << band.vertices.size()
      << " corners (at most 65,534)";
  for (size_t t = 0; t < band.cells.size(); ++t) {
    MeasuringBand::Cell& cell = band.cells[t];
    for (int k = 0; k < 4; ++k) {
      if (cell_edges[t][k] < 0) continue;
      const Edge& edge = edges[cell_edges[t][k]];
      const int side = edge.cells[0] == static_cast<int>(t) ? 1 : 0;
      cell.next[k] = edge.cells[side] < 0 ? MeasuringBand::kNone
                                          : static_cast<std::uint16_t>(edge.cells[side]);
      cell.entry[k] = static_cast<unsigned char>(edge.slots[side]);
      if (edge.a != cell.corners[k]) cell.reversed |= 1 << k;
    }
  }
  // A spanning forest of the corners that prefers the edges lying along the
  // plane (Kruskal's, by their rise across it at rest), so that a curve
  // crosses few of its edges: each a seed the cut has to look at.
  const int n = static_cast<int>(band.vertices.size());
  std::vector<double> rise(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    rise[e] =
        std::abs(across.dot(rest[band.vertices[edges[e].b]] - rest[band.vertices[edges[e].a]]));
  }
  std::vector<size_t> by_rise(edges.size());
  std::iota(by_rise.begin(), by_rise.end(), size_t{0});
  std::stable_sort(by_rise.begin(), by_rise.end(),
                   [&](size_t x, size_t y) { return rise[x] < rise[y]; });
  std::vector<int> tree(n);
  std::iota(tree.begin(), tree.end(), 0);
  auto root = [&](int k) {  // union–find with path halving (no recursion, however long a chain)
    while (tree[k] != k) k = tree[k] = tree[tree[k]];
    return k;
  };
  std::vector<std::vector<size_t>> forest(n);  // per corner, its forest edges
  for (size_t e : by_rise) {
    const int a = root(edges[e].a), b = root(edges[e].b);
    if (a == b) continue;
    tree[a] = b;
    forest[edges[e].a].push_back(e);
    forest[edges[e].b].push_back(e);
  }
  // Each tree hung from its lowest-numbered corner: a corner's parent and the seed of its edge to
  // it.
  auto seed_of = [&](size_t e) {
    return MeasuringBand::Seed{edges[e].a, edges[e].b, edges[e].cells[0], edges[e].slots[0]};
  };
  band.parent.assign(n, -1);
  band.corner_seeds.resize(n);
  std::vector<int> stack;
  for (int r = 0; r < n; ++r) {
    if (band.parent[r] >= 0) continue;
    band.parent[r] = r;
    stack.assign(1, r);
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      for (size_t e : forest[k]) {
        const int other = edges[e].a == k ? edges[e].b : edges[e].a;
        if (band.parent[other] >= 0) continue;
        band.parent[other] = k;
        band.corner_seeds[other] = seed_of(e);
        stack.push_back(other);
      }
    }
  }
  // The band's boundary edges (every open curve ends on two).
  for (size_t e = 0; e < edges.size(); ++e) {
    if (edges[e].cells[1] < 0) band.seeds.push_back(seed_of(e));
  }
  band.rim_side.assign(n, 0);
  return band;
}

bool CutBand(const MeasuringBand& band, const std::vector<Eigen::Vector3d>& v,
             const MeasuringPlane& plane, BandSection* section) {
  // Which side of the plane each corner is on.
  thread_local std::vector<double> distance;
  thread_local std::vector<unsigned char> below;
  const size_t n = band.vertices.size();
  distance.resize(n);
  below.resize(n);
  double* d = distance.data();
  const int* corner = band.vertices.data();
  // The walks below go from cell to cell in chains of dependent loads; in
  // the fit, posing the vertices has just pushed the cells out of the
  // nearer caches. Fetched ahead here, they arrive during the corners' passes.
  const char* const cell_bytes = reinterpret_cast<const char*>(band.cells.data());
  for (size_t b = 0; b < band.cells.size() * sizeof(MeasuringBand::Cell); b += 64)
    __builtin_prefetch(cell_bytes + b);
  // Two passes over the corners, without a branch per corner (about one in
  // ten is cut, in no pattern a predictor could learn): each one's distance
  // and side (no dependency from corner to corner), then whether a rim
  // corner changed side and the cut edges of the forest (to a corner's
  // parent) from the side bytes alone. Raw pointers, as the side bytes'
  // stores could alias the vectors' own.
  unsigned char* const side = below.data();
  const int* const parent = band.parent.data();
  const unsigned char* const rim = band.rim_side.data();
  const MeasuringBand::Seed* const corner_seeds = band.corner_seeds.data();
  thread_local std::vector<const MeasuringBand::Seed*> cut;
  cut.resize(n + band.seeds.size());
  const MeasuringBand::Seed** const cuts = cut.data();
  size_t num_cut = 0;
  unsigned char moved = 0;
  const Eigen::Vector3d* const position = v.data();
  auto pass = [&](auto&& distance_of) {
    for (size_t k = 0; k < n; ++k) {
      const double dk = distance_of(position[corner[k]]);
      d[k] = dk;
      side[k] = dk < 0;
    }
  };
  if (plane.normal == Eigen::Vector3d::UnitZ()) {
    // Horizontal planes (most of them): the same numbers without the zero terms.
    const double z = plane.point.z();
    pass([z](const Eigen::Vector3d& p) { return p.z() - z; });
  } else {
    const Eigen::Vector3d normal = plane.normal, point = plane.point;
    pass([normal, point](const Eigen::Vector3d& p) { return normal.dot(p - point); });
  }
  for (size_t k = 0; k < n; ++k) {
    const unsigned char below_k = side[k];
    moved |= rim[k] & (below_k ^ rim[k] >> 1);
    cuts[num_cut] = corner_seeds + k;
    num_cut += below_k != side[parent[k]];
  }
  for (const MeasuringBand::Seed& s : band.seeds) {
    cuts[num_cut] = &s;
    num_cut += side[s.a] != side[s.b];
  }
  // Each curve is followed from a seed through the cells, across the two
  // cut edges of each of its triangles, to where it closes or leaves the
  // band; its cells' curves are stamped so that its other seeds are passed over.
  const size_t num_cells = band.cells.size();
  thread_local std::vector<unsigned> stamp;
  thread_local unsigned generation = 0;
  if (stamp.size() < 2 * num_cells) stamp.resize(2 * num_cells, 0);
  if (++generation == 0) {
    std::fill(stamp.begin(), stamp.end(), 0);
    generation = 1;
  }
  const MeasuringBand::Cell* cells = band.cells.data();
  // Where the plane cuts the edge from corner a to corner b (as interpolated).
  auto cut_point = [&](int a, int b) { return EdgeCut(v[corner[a]], v[corner[b]], d[a], d[b]); };
  // How a curve entering cell `c` through slot `s` goes on: chosen by table,
  // not branches (which way follows no pattern a predictor could learn).
  auto exit_of = [&](int c, int s) {
    const std::uint16_t* q = cells[c].corners;
    return kCellExits[side[q[0]] | side[q[1]] << 1 | side[q[2]] << 2 | side[q[3]] << 3][s];
  };
  // A walk along a curve: into cell t through slot s, then on through the
  // cells' other cut edges, each step writing a cut point to out[n++] (a
  // curve has a point per cell curve at most, two per cell).
  struct Walk {
    int t, s;
    Eigen::Vector3d* out;
    size_t n;
  };
  enum Step { kOn, kMet, kEnded };
  unsigned* const stamped = stamp.data();
  auto step = [&](Walk* w) {
    if (w->t == MeasuringBand::kNone) return kEnded;  // out of the band
    const CellExit exit = exit_of(w->t, w->s);
    unsigned& mark = stamped[2 * w->t + exit.curve];
    if (mark == generation) {
      --w->n;  // into a cell curve the other walk (or this one) left: its cut point is there
               // already
      return kMet;
    }
    mark = generation;
    const MeasuringBand::Cell& cell = cells[w->t];
    const int from = cell.corners[exit.slot], to = cell.corners[(exit.slot + 1) & 3];
    const bool reversed = cell.reversed >> exit.slot & 1;
    w->out[w->n++] = cut_point(reversed ? to : from, reversed ? from : to);
    w->s = cell.entry[exit.slot];
    w->t = cell.next[exit.slot];
    return kOn;
  };
  section->points.clear();
  section->curve_start.clear();
  section->closed.clear();
  // Each curve is followed both ways from its seed at once (two chains of
  // dependent loads, which the processor overlaps) until the walks meet or
  // both leave the band; it is written from the end of the backward walk.
  // A closed curve then starts where the walks met rather than at the seed,
  // which changes no hull. A plane with a floor then drops the points below
  // it, splitting the curve where they were.
  const bool floored = plane.min_z > -1e300;
  thread_local std::vector<Eigen::Vector3d> forward, backward, curve;
  if (forward.size() < 2 * num_cells) {
    forward.resize(2 * num_cells);
    backward.resize(2 * num_cells);
  }
  std::vector<Eigen::Vector3d>* out = floored ? &curve : &section->points;
  for (size_t k = 0; k < num_cut; ++k) {
    const MeasuringBand::Seed& seed = *cut[k];
    if (stamped[2 * seed.cell + exit_of(seed.cell, seed.slot).curve] == generation) continue;
    const MeasuringBand::Cell& first = cells[seed.cell];
    Walk ahead{seed.cell, seed.slot, forward.data(), 0},
        back{first.next[seed.slot], first.entry[seed.slot], backward.data(), 0};
    Step a = kOn, b = kOn;
    while (a == kOn || b == kOn) {
      if (a == kOn) a = step(&ahead);
      if (a == kMet) break;
      if (b == kOn) b = step(&back);
      if (b == kMet) break;
    }
    const bool closed = a == kMet || b == kMet;
    const size_t start = floored ? 0 : out->size();
    if (floored) out->clear();
    out->insert(out->end(), std::make_reverse_iterator(backward.data() + back.n),
                std::make_reverse_iterator(backward.data()));
    out->push_back(cut_point(seed.a, seed.b));
    out->insert(out->end(), forward.data(), forward.data() + ahead.n);
    if (!floored) {
      section->curve_start.push_back(static_cast<int>(start));
      section->closed.push_back(closed);
      continue;
    }
    const size_t curves = section->curve_start.size();
    bool open = false;
    for (const Eigen::Vector3d& q : curve) {
      if (q.z() < plane.min_z) {
        open = false;
        continue;
      }
      if (!open) section->curve_start.push_back(static_cast<int>(section->points.size()));
      open = true;
      section->points.push_back(q);
    }
    // A closed curve stays closed unless the floor cut it.
    section->closed.resize(section->curve_start.size(),
                           closed && section->curve_start.size() == curves + 1);
  }
  section->curve_start.push_back(static_cast<int>(section->points.size()));
  return !moved;
}

bool CurvesAroundThePoint(const BandSection& section, const MeasuringPlane& plane,
                          const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                          BandSection* around) {
  around->points.clear();
  around->curve_start.clear();
  around->closed.clear();
  auto flat = [&](const Eigen::Vector3d& q) {
    return Eigen::Vector2d(e1.dot(q - plane.point), e2.dot(q - plane.point));
  };
  for (size_t c = 0; c + 1 < section.curve_start.size(); ++c) {
    if (!section.closed[c]) continue;
    // Its winding number about the point: signed crossings of the ray along e1.
    const int begin = section.curve_start[c], end = section.curve_start[c + 1];
    int winding = 0;
    for (int i = begin; i < end; ++i) {
      const Eigen::Vector2d a = flat(section.points[i]),
                            b = flat(section.points[i + 1 < end ? i + 1 : begin]);
      const double side = a.x() * b.y() - a.y() * b.x();  // > 0: the origin is left of a → b
      if (a.y() <= 0 && b.y() > 0 && side > 0) ++winding;
      if (a.y() > 0 && b.y() <= 0 && side < 0) --winding;
    }
    if (winding == 0) continue;
    around->curve_start.push_back(static_cast<int>(around->points.size()));
    around->closed.push_back(1);
    around->points.insert(around->points.end(), section.points.begin() + begin,
                          section.points.begin() + end);
  }
  if (around->points.empty()) return false;
  around->curve_start.push_back(static_cast<int>(around->points.size()));
  return true;
}

void SectionHull(const BandSection& section, const MeasuringPlane& plane, const Eigen::Vector3d& e1,
                 const Eigen::Vector3d& e2, std::vector<Eigen::Vector2d>* hull) {
  thread_local std::vector<Eigen::Vector2d> flat, scratch, merged, passed_over;
  flat.resize(section.points.size());
  for (size_t k = 0; k < flat.size(); ++k) {
    const Eigen::Vector3d q = section.points[k] - plane.point;
    flat[k] = {e1.dot(q), e2.dot(q)};
  }
  const size_t curves = section.curve_start.size() - 1;
  std::vector<Eigen::Vector2d>* out = curves == 1 ? hull : &merged;
  out->clear();
  passed_over.clear();
  for (size_t c = 0; c < curves; ++c) {
    AppendPolylineHull(flat.data() + section.curve_start[c],
                       section.curve_start[c + 1] - section.curve_start[c], out, &scratch,
                       &passed_over);
  }
  // Several curves: the hull of their hulls.
  if (curves != 1) ConvexHullInto(&merged, hull);
  // A curve that crosses itself (where the shape makes the skin fold through
  // itself) can make Melkman's hull miss points: then the hull of all the
  // points by sorting. Only the points a curve's hull passed over can lie
  // outside the hull of the hulls.
  if (!IsConvexHullOf(*hull, passed_over.data(), passed_over.size())) {
    ConvexHullInto(&flat, hull);
  } else if (curves == 1) {
    StartAtLowerLeft(hull);  // the perimeter then sums as the monotone chain's, to the last bit
  }
}

}  // namespace d3p
