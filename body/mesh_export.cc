#include "body/mesh_export.h"

#include <Eigen/Geometry>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {
namespace {

// Triangles in chart order (stable), for grouping.
std::vector<int> TrianglesByChart(const BodyModel& m) {
  std::vector<int> order(m.num_triangles());
  for (int t = 0; t < m.num_triangles(); ++t) order[t] = t;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return m.triangle_charts[a] < m.triangle_charts[b]; });
  return order;
}

// Unique (vertex, UV) pairs: glTF and PLY-free viewers need one UV per vertex.
struct SplitVertices {
  std::vector<int> source;  // split vertex → model vertex
  std::vector<Eigen::Vector2f> uv;
  std::vector<std::array<int, 3>> triangles;
};
SplitVertices SplitAtSeams(const BodyModel& m) {
  SplitVertices s;
  std::map<std::tuple<int, float, float>, int> index;
  for (int t = 0; t < m.num_triangles(); ++t) {
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const auto key =
          std::make_tuple(m.triangles[t][k], m.corner_uvs[t][k].x(), m.corner_uvs[t][k].y());
      auto it = index.find(key);
      if (it == index.end()) {
        it = index.emplace(key, static_cast<int>(s.source.size())).first;
        s.source.push_back(m.triangles[t][k]);
        s.uv.push_back(m.corner_uvs[t][k]);
      }
      tri[k] = it->second;
    }
    s.triangles.push_back(tri);
  }
  return s;
}

}  // namespace

std::string BodyToObj(const BodyModel& m, const std::vector<Eigen::Vector3d>& v) {
  std::ostringstream s;
  s.precision(7);
  s << "# d3p body '" << m.name << "': " << v.size() << " vertices, " << m.num_triangles()
    << " triangles; metres, z up, x forward; groups are DensePose charts\n";
  for (const auto& p : v) s << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& c : m.corner_uvs) {
    for (const auto& uv : c) s << "vt " << uv.x() << ' ' << uv.y() << '\n';
  }
  int group = -1;
  for (int t : TrianglesByChart(m)) {
    if (m.triangle_charts[t] != group) {
      group = m.triangle_charts[t];
      s << "g chart_" << group << '\n';
    }
    s << 'f';
    for (int k = 0; k < 3; ++k) s << ' ' << m.triangles[t][k] + 1 << '/' << 3 * t + k + 1;
    s << '\n';
  }
  return s.str();
}

std::string BodyToPly(const BodyModel& m, const std::vector<Eigen::Vector3d>& v) {
  std::ostringstream s;
  s.precision(7);
  s << "ply\nformat ascii 1.0\ncomment d3p body " << m.name
    << "; metres, z up; chart = DensePose chart 1..24\n"
    << "element vertex " << v.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
    << "element face " << m.num_triangles() << "\nproperty list uchar int vertex_indices\n"
    << "property list uchar float texcoord\nproperty uchar chart\nend_header\n";
  for (const auto& p : v) s << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (int t = 0; t < m.num_triangles(); ++t) {
    s << "3 " << m.triangles[t][0] << ' ' << m.triangles[t][1] << ' ' << m.triangles[t][2] << " 6";
    for (const auto& uv : m.corner_uvs[t]) s << ' ' << uv.x() << ' ' << uv.y();
    s << ' ' << int(m.triangle_charts[t]) << '\n';
  }
  return s.str();
}

std::string BodyToGlb(const BodyModel& m, const BodyParameters& p) {
  const Skeleton& skeleton = Skeleton::Default();
  const int nj = skeleton.num_joints();
  // Bind geometry: the shaped body at rest; pose: the node transforms.
  BodyEvaluator rest(m);
  BodyParameters shaped = p;
  shaped.pose.setZero();
  rest.Evaluate(shaped);
  BodyEvaluator posed(m);
  posed.EvaluateKeypoints(p);
  // d3p (x fwd, y left, z up) → glTF (y up, +z toward the viewer): x_g = y, y_g = z, z_g = x.
  Eigen::Matrix3d to_gl;
  to_gl << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  const SplitVertices split = SplitAtSeams(m);
  const size_t n = split.source.size();
  std::string bin;
  auto align = [&] {
    while (bin.size() % 4) bin.push_back('\0');
  };
  auto put_float = [&](float x) { bin.append(reinterpret_cast<const char*>(&x), 4); };
  nlohmann::json views = nlohmann::json::array(), accessors = nlohmann::json::array();
  auto add_view = [&](size_t start, int target) {
    nlohmann::json view = {
        {"buffer", 0}, {"byteOffset", start}, {"byteLength", bin.size() - start}};
    if (target) view["target"] = target;
    views.push_back(view);
    return static_cast<int>(views.size() - 1);
  };
  // Positions with bounds.
  size_t start = bin.size();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (int src : split.source) {
    const Eigen::Vector3f q = (to_gl * rest.vertices()[src]).cast<float>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    for (int k = 0; k < 3; ++k) put_float(q[k]);
  }
  accessors.push_back({{"bufferView", add_view(start, 34962)},
                       {"componentType", 5126},
                       {"count", n},
                       {"type", "VEC3"},
                       {"min", {lo.x(), lo.y(), lo.z()}},
                       {"max", {hi.x(), hi.y(), hi.z()}}});
  start = bin.size();
  for (const auto& uv : split.uv) {
    put_float(uv.x());
    put_float(1.0f - uv.y());  // glTF's UV origin is the top-left
  }
  accessors.push_back({{"bufferView", add_view(start, 34962)},
                       {"componentType", 5126},
                       {"count", n},
                       {"type", "VEC2"}});
  start = bin.size();
  for (int src : split.source) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      const std::uint16_t j =
          static_cast<std::uint16_t>(std::max(0, m.mesh.influence_joints[src][k]));
      bin.append(reinterpret_cast<const char*>(&j), 2);
    }
  }
  accessors.push_back({{"bufferView", add_view(start, 34962)},
                       {"componentType", 5123},
                       {"count", n},
                       {"type", "VEC4"}});
  start = bin.size();
  for (int src : split.source) {
    for (int k = 0; k < kMaxInfluences; ++k)
      put_float(static_cast<float>(m.mesh.influence_weights[src][k]));
  }
  accessors.push_back({{"bufferView", add_view(start, 34962)},
                       {"componentType", 5126},
                       {"count", n},
                       {"type", "VEC4"}});
  start = bin.size();
  for (const auto& t : split.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = static_cast<std::uint32_t>(t[k]);
      bin.append(reinterpret_cast<const char*>(&i), 4);
    }
  }
  accessors.push_back({{"bufferView", add_view(start, 34963)},
                       {"componentType", 5125},
                       {"count", 3 * split.triangles.size()},
                       {"type", "SCALAR"}});
  // Inverse bind matrices: the rest joint frames are axis-aligned in d3p, so the
  // inverse is a translation by −joint (in glTF axes). Column-major.
  align();
  start = bin.size();
  for (int j = 0; j < nj; ++j) {
    const Eigen::Vector3d r = to_gl * rest.Joint(j);
    const float mat[16] = {
        1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(-r.x()), float(-r.y()), float(-r.z()), 1};
    for (float x : mat) put_float(x);
  }
  accessors.push_back({{"bufferView", add_view(start, 0)},
                       {"componentType", 5126},
                       {"count", nj},
                       {"type", "MAT4"}});
  // Nodes: one per joint, local transforms of the pose; the mesh node last.
  nlohmann::json nodes = nlohmann::json::array();
  for (int j = 0; j < nj; ++j) {
    const int parent = skeleton.joint(j).parent;
    const Eigen::Isometry3d& world = posed.kinematics().world_from_joint(j);
    Eigen::Matrix3d r_parent = Eigen::Matrix3d::Identity();
    Eigen::Vector3d o_parent = Eigen::Vector3d::Zero();
    if (parent >= 0) {
      r_parent = posed.kinematics().world_from_joint(parent).linear();
      o_parent = posed.kinematics().world_from_joint(parent).translation();
    }
    const Eigen::Matrix3d local_r =
        to_gl * (r_parent.transpose() * world.linear()) * to_gl.transpose();
    const Eigen::Vector3d local_t =
        to_gl * (r_parent.transpose() * (world.translation() - o_parent));
    const Eigen::Quaterniond q(local_r);
    nlohmann::json node = {{"name", skeleton.joint(j).name},
                           {"translation", {local_t.x(), local_t.y(), local_t.z()}},
                           {"rotation", {q.x(), q.y(), q.z(), q.w()}}};
    nlohmann::json children = nlohmann::json::array();
    for (int c = 0; c < nj; ++c) {
      if (skeleton.joint(c).parent == j) children.push_back(c);
    }
    if (!children.empty()) node["children"] = children;
    nodes.push_back(node);
  }
  nodes.push_back({{"name", m.name}, {"mesh", 0}, {"skin", 0}});
  nlohmann::json joints = nlohmann::json::array();
  for (int j = 0; j < nj; ++j) joints.push_back(j);
  nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}, {"generator", "d3p body export"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0, nj}}}}},
      {"nodes", nodes},
      {"meshes",
       {{{"name", m.name},
         {"primitives",
          {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}, {"JOINTS_0", 2}, {"WEIGHTS_0", 3}}},
            {"indices", 4},
            {"mode", 4}}}}}}},
      {"skins", {{{"joints", joints}, {"inverseBindMatrices", 5}, {"skeleton", 0}}}},
      {"accessors", accessors},
      {"bufferViews", views},
      {"buffers", {{{"byteLength", bin.size()}}}},
  };
  align();
  std::string json = gltf.dump();
  while (json.size() % 4) json.push_back(' ');
  std::string out;
  auto put_u32 = [&](std::uint32_t x) { out.append(reinterpret_cast<const char*>(&x), 4); };
  put_u32(0x46546C67);  // "glTF"
  put_u32(2);
  put_u32(static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  put_u32(static_cast<std::uint32_t>(json.size()));
  put_u32(0x4E4F534A);  // "JSON"
  out += json;
  put_u32(static_cast<std::uint32_t>(bin.size()));
  put_u32(0x004E4942);  // "BIN"
  out += bin;
  return out;
}

void ExportBody(const BodyModel& model, const BodyParameters& parameters,
                const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".glb") {
    WriteFileAtomic(path, BodyToGlb(model, parameters));
    return;
  }
  BodyEvaluator evaluator(model);
  evaluator.Evaluate(parameters);
  if (ext == ".obj")
    WriteFileAtomic(path, BodyToObj(model, evaluator.vertices()));
  else if (ext == ".ply")
    WriteFileAtomic(path, BodyToPly(model, evaluator.vertices()));
  else
    ThrowInputError(path.string(), "extension", "unknown export format (use .obj, .ply or .glb)",
                    ext);
}

}  // namespace d3p
