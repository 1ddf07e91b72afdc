#include "body/mesh_topology.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "core/error.h"

namespace d3p {
namespace {

using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

}  // namespace

std::uint64_t EdgeKey(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) |
         static_cast<std::uint32_t>(std::max(a, b));
}

std::string MeshTopologySummary::BriefReport() const {
  std::ostringstream s;
  s << vertices << " vertices, " << triangles << " triangles, " << edges << " edges; " << components
    << " component(s), Euler characteristic " << euler_characteristic << "; "
    << (closed() ? "closed" : std::to_string(boundary_edges) + " boundary edges") << ", "
    << (manifold() ? "2-manifold"
                   : std::to_string(rejected_faces) + " non-manifold faces, " +
                         std::to_string(unused_vertices) + " unused vertices");
  if (closed() && manifold() && components == 1) s << ", genus " << genus();
  return s.str();
}

MeshTopologySummary AnalyzeTopology(int num_vertices, const Triangles& triangles) {
  MeshTopologySummary r;
  r.vertices = num_vertices;
  r.triangles = static_cast<int>(triangles.size());
  OmMesh mesh;
  std::vector<OmMesh::VertexHandle> handles;
  for (int i = 0; i < num_vertices; ++i) handles.push_back(mesh.add_vertex(OmMesh::Point(0, 0, 0)));
  // OpenMesh prints a line for each refused face; the count is what matters here.
  omerr().disable();
  for (const auto& t : triangles) {
    if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= num_vertices || t[1] >= num_vertices ||
        t[2] >= num_vertices) {
      ++r.rejected_faces;
      continue;
    }
    if (!mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]).is_valid()) ++r.rejected_faces;
  }
  omerr().enable();
  r.edges = static_cast<int>(mesh.n_edges());
  for (const auto& h : mesh.halfedges()) {
    if (h.is_boundary()) ++r.boundary_edges;
  }
  std::vector<int> component(num_vertices, -1);
  for (int i = 0; i < num_vertices; ++i) {
    if (component[i] >= 0) continue;
    if (mesh.valence(mesh.vertex_handle(i)) == 0) {
      ++r.unused_vertices;
      continue;
    }
    std::vector<int> stack = {i};
    component[i] = r.components;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (auto w = mesh.vv_iter(mesh.vertex_handle(v)); w.is_valid(); ++w) {
        if (component[w->idx()] < 0) {
          component[w->idx()] = r.components;
          stack.push_back(w->idx());
        }
      }
    }
    ++r.components;
  }
  r.euler_characteristic =
      (num_vertices - r.unused_vertices) - r.edges + static_cast<int>(mesh.n_faces());
  return r;
}

std::vector<Eigen::Vector3d> VertexNormals(const std::vector<Eigen::Vector3d>& vertices,
                                           const Triangles& triangles) {
  std::vector<Eigen::Vector3d> normals(vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : triangles) {
    const Eigen::Vector3d n =
        (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int v : t) normals[v] += n;
  }
  for (auto& n : normals)
    if (n.squaredNorm() > 0) n.normalize();
  return normals;
}

std::vector<std::array<int, 3>> TriangleNeighbours(int num_vertices, const Triangles& triangles) {
  (void)num_vertices;
  std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>>
      edges;  // edge → (triangle, k)
  edges.reserve(triangles.size() * 2);
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      edges[EdgeKey(triangles[t][k], triangles[t][(k + 1) % 3])].emplace_back(static_cast<int>(t),
                                                                              k);
  }
  std::vector<std::array<int, 3>> out(triangles.size(), {-1, -1, -1});
  for (const auto& [key, list] : edges) {
    if (list.size() != 2) continue;  // boundary or non-manifold: no unique neighbour
    out[list[0].first][list[0].second] = list[1].first;
    out[list[1].first][list[1].second] = list[0].first;
  }
  return out;
}

std::vector<int> MirrorVertexMap(const std::vector<Eigen::Vector3d>& vertices, double tolerance) {
  // Hash on a grid of cell `tolerance`; look in the neighbouring cells.
  auto cell = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / tolerance)),
                           static_cast<int>(std::floor(p.y() / tolerance)),
                           static_cast<int>(std::floor(p.z() / tolerance)));
  };
  auto key = [](const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(c.y() & 0x1fffff) << 21) |
           static_cast<std::uint64_t>(c.z() & 0x1fffff);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> grid;
  for (size_t i = 0; i < vertices.size(); ++i)
    grid[key(cell(vertices[i]))].push_back(static_cast<int>(i));
  std::vector<int> mirror(vertices.size(), -1);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Eigen::Vector3d m(vertices[i].x(), -vertices[i].y(), vertices[i].z());
    const Eigen::Vector3i c = cell(m);
    double best = tolerance;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid.end()) continue;
          for (int j : it->second) {
            const double d = (vertices[j] - m).norm();
            if (d <= best) {
              best = d;
              mirror[i] = j;
            }
          }
        }
      }
    }
  }
  return mirror;
}

std::vector<int> MirrorTriangleMap(const Triangles& triangles,
                                   const std::vector<int>& vertex_mirror) {
  std::map<std::array<int, 3>, int> index;
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> s = triangles[t];
    std::sort(s.begin(), s.end());
    index[s] = static_cast<int>(t);
  }
  std::vector<int> out(triangles.size(), -1);
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::array<int, 3> m;
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      m[k] = vertex_mirror[triangles[t][k]];
      ok = ok && m[k] >= 0;
    }
    if (!ok) continue;
    std::sort(m.begin(), m.end());
    const auto it = index.find(m);
    if (it != index.end()) out[t] = it->second;
  }
  return out;
}

namespace {

// Whether segment pq crosses triangle abc (strictly inside, Möller–Trumbore).
bool SegmentHitsTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-18) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u <= 0 || u >= 1) return false;
  const Eigen::Vector3d qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v <= 0 || u + v >= 1) return false;
  const double t = inv * e2.dot(qv);
  return t > 0 && t < 1;
}

bool TrianglesIntersect(const std::array<Eigen::Vector3d, 3>& s,
                        const std::array<Eigen::Vector3d, 3>& t) {
  for (int k = 0; k < 3; ++k) {
    if (SegmentHitsTriangle(s[k], s[(k + 1) % 3], t[0], t[1], t[2])) return true;
    if (SegmentHitsTriangle(t[k], t[(k + 1) % 3], s[0], s[1], s[2])) return true;
  }
  return false;
}

}  // namespace

std::vector<std::pair<int, int>> FindSelfIntersections(const std::vector<Eigen::Vector3d>& vertices,
                                                       const Triangles& triangles,
                                                       size_t max_pairs) {
  // Uniform grid over triangle bounding boxes; cell about twice the mean edge.
  double mean_edge = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& t : triangles) {
    mean_edge += (vertices[t[0]] - vertices[t[1]]).norm();
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(vertices[t[k]]);
      hi = hi.cwiseMax(vertices[t[k]]);
    }
  }
  std::vector<std::pair<int, int>> hits;
  if (triangles.empty()) return hits;
  const double cell = 2 * mean_edge / static_cast<double>(triangles.size());
  auto index = [&](const Eigen::Vector3d& p) { return ((p - lo) / cell).cast<int>().eval(); };
  const Eigen::Vector3i dims = index(hi) + Eigen::Vector3i::Ones();
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  auto key = [&](int x, int y, int z) {
    return (static_cast<std::int64_t>(z) * dims.y() + y) * dims.x() + x;
  };
  for (size_t t = 0; t < triangles.size(); ++t) {
    Eigen::Vector3d a = vertices[triangles[t][0]]
                            .cwiseMin(vertices[triangles[t][1]])
                            .cwiseMin(vertices[triangles[t][2]]);
    Eigen::Vector3d b = vertices[triangles[t][0]]
                            .cwiseMax(vertices[triangles[t][1]])
                            .cwiseMax(vertices[triangles[t][2]]);
    const Eigen::Vector3i i0 = index(a), i1 = index(b);
    for (int z = i0.z(); z <= i1.z(); ++z)
      for (int y = i0.y(); y <= i1.y(); ++y)
        for (int x = i0.x(); x <= i1.x(); ++x) grid[key(x, y, z)].push_back(static_cast<int>(t));
  }
  std::unordered_map<std::uint64_t, bool> tested;
  for (const auto& [k, list] : grid) {
    for (size_t i = 0; i < list.size(); ++i) {
      for (size_t j = i + 1; j < list.size(); ++j) {
        const int s = std::min(list[i], list[j]), t = std::max(list[i], list[j]);
        bool shared = false;
        for (int a : triangles[s])
          for (int b : triangles[t]) shared = shared || a == b;
        if (shared) continue;
        const std::uint64_t pair = EdgeKey(s, t);
        if (!tested.emplace(pair, true).second) continue;
        const std::array<Eigen::Vector3d, 3> ps = {
            vertices[triangles[s][0]], vertices[triangles[s][1]], vertices[triangles[s][2]]};
        const std::array<Eigen::Vector3d, 3> pt = {
            vertices[triangles[t][0]], vertices[triangles[t][1]], vertices[triangles[t][2]]};
        if (TrianglesIntersect(ps, pt)) {
          hits.emplace_back(s, t);
          if (hits.size() >= max_pairs) return hits;
        }
      }
    }
  }
  std::sort(hits.begin(), hits.end());
  return hits;
}

std::vector<std::vector<int>> VertexRings(int num_vertices, const Triangles& triangles) {
  std::vector<std::vector<int>> ring(num_vertices);
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      ring[t[k]].push_back(t[(k + 1) % 3]);
      ring[t[k]].push_back(t[(k + 2) % 3]);
    }
  }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return ring;
}

QuadFans FindQuadFans(int num_vertices, const Triangles& triangles,
                      const std::vector<std::uint8_t>& labels) {
  std::vector<int> uses(num_vertices, 0);
  for (const auto& t : triangles) {
    for (int i : t) ++uses[i];
  }
  QuadFans fans;
  fans.fan.assign(triangles.size(), -1);
  for (size_t t = 0; t + 4 <= triangles.size(); ++t) {
    const int c = triangles[t][2];
    if (uses[c] != 4) continue;
    bool fan = true;
    for (int k = 0; k < 4 && fan; ++k) {
      const auto& tk = triangles[t + k];
      fan = tk[2] == c && tk[1] == triangles[t + (k + 1) % 4][0] &&
            (labels.empty() || labels[t + k] == labels[t]);
    }
    if (!fan) continue;
    const int q = static_cast<int>(fans.quads.size());
    fans.quads.push_back(
        {triangles[t][0], triangles[t + 1][0], triangles[t + 2][0], triangles[t + 3][0]});
    fans.first_triangle.push_back(static_cast<int>(t));
    for (int k = 0; k < 4; ++k) fans.fan[t + k] = q;
    t += 3;
  }
  return fans;
}

namespace {

void SortUnique(std::vector<int>* x) {
  std::sort(x->begin(), x->end());
  x->erase(std::unique(x->begin(), x->end()), x->end());
}

// Uniform Laplacian steps (λ = 0.5) on the vertices of `region` (each once).
void RelaxRegion(std::vector<Eigen::Vector3d>* vertices, const std::vector<std::vector<int>>& ring,
                 const std::vector<int>& region, int steps) {
  std::vector<Eigen::Vector3d> moved(region.size());
  for (int step = 0; step < steps; ++step) {
    for (size_t i = 0; i < region.size(); ++i) {
      const int v = region[i];
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int w : ring[v]) mean += (*vertices)[w];
      moved[i] = 0.5 * (*vertices)[v] + 0.5 * mean / static_cast<double>(ring[v].size());
    }
    for (size_t i = 0; i < region.size(); ++i) (*vertices)[region[i]] = moved[i];
  }
}

}  // namespace

void GrowRegion(const std::vector<std::vector<int>>& ring, int rings, std::vector<int>* region) {
  SortUnique(region);
  for (int r = 0; r < rings; ++r) {
    const size_t inner = region->size();
    for (size_t i = 0; i < inner; ++i) {
      const int a = (*region)[i];
      region->insert(region->end(), ring[a].begin(), ring[a].end());
    }
    SortUnique(region);
  }
}

std::vector<std::pair<int, int>> RelaxSelfIntersections(std::vector<Eigen::Vector3d>* vertices,
                                                        const Triangles& triangles,
                                                        int max_rounds) {
  const std::vector<std::vector<int>> ring =
      VertexRings(static_cast<int>(vertices->size()), triangles);
  auto hits = FindSelfIntersections(*vertices, triangles, 100000);
  for (int round = 0; round < max_rounds && !hits.empty(); ++round) {
    std::vector<int> region;
    for (const auto& [a, b] : hits) {
      for (int t : {a, b}) region.insert(region.end(), triangles[t].begin(), triangles[t].end());
    }
    GrowRegion(ring, 1, &region);
    RelaxRegion(vertices, ring, region, 3);
    hits = FindSelfIntersections(*vertices, triangles, 100000);
  }
  return hits;
}

CreaseRelaxer::CreaseRelaxer(int num_vertices, const Triangles& triangles,
                             std::vector<bool> eligible, double max_degrees)
    : triangles_(triangles),
      eligible_(std::move(eligible)),
      min_cos_(std::cos(max_degrees * std::numbers::pi / 180)),
      ring_(VertexRings(num_vertices, triangles)),
      neighbours_(TriangleNeighbours(num_vertices, triangles)) {
  D3P_REQUIRE(eligible_.size() == triangles.size())
      << eligible_.size() << " eligibility marks for " << triangles.size() << " triangles";
}

std::vector<std::array<int, 2>> CreaseRelaxer::SharpEdges(
    const std::vector<Eigen::Vector3d>& v) const {
  std::vector<Eigen::Vector3d> normal(triangles_.size());
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const auto& c = triangles_[t];
    normal[t] = (v[c[1]] - v[c[0]]).cross(v[c[2]] - v[c[0]]).normalized();
  }
  std::vector<std::array<int, 2>> sharp;
  for (size_t t = 0; t < triangles_.size(); ++t) {
    if (!eligible_[t]) continue;
    for (int u : neighbours_[t]) {
      if (u > static_cast<int>(t) && eligible_[u] && normal[t].dot(normal[u]) < min_cos_)
        sharp.push_back({static_cast<int>(t), u});
    }
  }
  return sharp;
}

bool CreaseRelaxer::AddSharpRegion(const std::vector<Eigen::Vector3d>& v, int rings,
                                   std::vector<int>* region) const {
  std::vector<int> grown;
  for (const auto& pair : SharpEdges(v)) {
    for (int t : pair) grown.insert(grown.end(), triangles_[t].begin(), triangles_[t].end());
  }
  if (grown.empty()) return false;
  GrowRegion(ring_, rings, &grown);
  region->insert(region->end(), grown.begin(), grown.end());
  SortUnique(region);
  return true;
}

int CreaseRelaxer::CountSharp(const std::vector<Eigen::Vector3d>& v) const {
  return static_cast<int>(SharpEdges(v).size());
}

void CreaseRelaxer::Relax(std::vector<Eigen::Vector3d>* field, const std::vector<int>& region,
                          int steps) const {
  RelaxRegion(field, ring_, region, steps);
}

int CreaseRelaxer::RelaxVertices(std::vector<Eigen::Vector3d>* vertices, int max_rounds) const {
  std::vector<int> region;
  for (int round = 0; round < max_rounds; ++round) {
    region.clear();
    if (!AddSharpRegion(*vertices, 2 + round / 4, &region)) return 0;
    RelaxRegion(vertices, ring_, region, 3);
  }
  return CountSharp(*vertices);
}

}  // namespace d3p
