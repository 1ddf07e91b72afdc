#include "model_build/template_body.h"

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <string_view>

#include "body/mesh_topology.h"
#include "body/skinning.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"
#include "model_build/makehuman_import.h"
#include "model_build/rest_pose.h"

namespace d3p {

std::vector<Eigen::Vector3d> ReadMakeHumanTarget(const std::filesystem::path& path,
                                                 int num_vertices) {
  std::filesystem::path p = path;
  std::string text = ReadTextFile(p);
  for (int hop = 0; hop < 4; ++hop) {
    std::string_view t = text;
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.remove_suffix(1);
    if (t.find('\n') != std::string_view::npos || !t.ends_with(".target")) break;
    p = p.parent_path() / std::string(t);
    text = ReadTextFile(p);
  }
  std::vector<Eigen::Vector3d> offsets(num_vertices, Eigen::Vector3d::Zero());
  for (const VertexOffset& o : ParseMakeHumanTarget(text, p.string(), num_vertices))
    offsets[o.vertex] = o.offset;
  return offsets;
}

MakeHumanMix::MakeHumanMix(const MakeHumanAssets& assets,
                           const std::filesystem::path& makehuman_dir, double male_share)
    : male_share_(male_share) {
  const int nb = static_cast<int>(assets.base.positions.size());
  const std::filesystem::path macro = makehuman_dir / "targets/macrodetails";
  for (int male = 0; male < 2; ++male) {
    const std::string sex = male ? "male" : "female";
    auto read = [&](const std::string& name) { return ReadMakeHumanTarget(macro / name, nb); };
    sex_[male] = read("caucasian-" + sex + "-young.target");
    heavy_[male] = read("universal-" + sex + "-young-averagemuscle-maxweight.target");
    muscle_[male] = read("universal-" + sex + "-young-maxmuscle-averageweight.target");
    heavy_muscle_[male] = read("universal-" + sex + "-young-maxmuscle-maxweight.target");
  }
  foot_.assign(nb, 0.0);
  for (const auto& [bone_name, list] : assets.weights) {
    const int bone = assets.rig.FindBone(bone_name);
    if (bone < 0) continue;
    const std::string joint = D3pJointForMakeHumanBone(assets.rig, bone);
    if (!joint.ends_with("ankle") && !joint.ends_with("toe")) continue;
    for (const auto& [vertex, w] : list) foot_[vertex] += w;
  }
}

std::vector<Eigen::Vector3d> MakeHumanMix::Offsets(const MakeHumanAmounts& amounts) const {
  return Offsets(amounts, male_share_);
}

std::vector<Eigen::Vector3d> MakeHumanMix::Offsets(const MakeHumanAmounts& amounts,
                                                   double male_share) const {
  const size_t nb = foot_.size();
  const double w = amounts.weight, u = amounts.muscle;
  std::vector<Eigen::Vector3d> o(nb, Eigen::Vector3d::Zero());
  for (int male = 0; male < 2; ++male) {
    const double share = male ? male_share : 1 - male_share;
    for (size_t i = 0; i < nb; ++i) {
      // The feet keep their shape: the weight and muscle targets swell the toes into each other.
      const double body = 1 - std::min(foot_[i], 1.0);
      const Eigen::Vector3d build = (1 - u) * w * heavy_[male][i] + u * (1 - w) * muscle_[male][i] +
                                    u * w * heavy_muscle_[male][i];
      o[i] += share * (sex_[male][i] + body * build);
    }
  }
  return o;
}

void Symmetrize(BodyModel* m, const std::vector<int>& mirror) {
  const Skeleton& skeleton = Skeleton::Default();
  std::vector<int> twin(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const std::string& name = skeleton.joint(j).name;
    twin[j] = j;
    if (name.starts_with("left_")) twin[j] = skeleton.FindJoint("right_" + name.substr(5));
    if (name.starts_with("right_")) twin[j] = skeleton.FindJoint("left_" + name.substr(6));
  }
  auto& v = m->mesh.rest_vertices;
  const std::vector<Eigen::Vector3d> old = v;
  for (size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector3d& o = old[mirror[i]];
    v[i] = 0.5 * (old[i] + Eigen::Vector3d(o.x(), -o.y(), o.z()));
  }
  const std::vector<Eigen::Vector3d> joints = m->rest.joint_positions;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const Eigen::Vector3d& o = joints[twin[j]];
    m->rest.joint_positions[j] = 0.5 * (joints[j] + Eigen::Vector3d(o.x(), -o.y(), o.z()));
  }
  const auto old_joints = m->mesh.influence_joints;
  const auto old_weights = m->mesh.influence_weights;
  for (size_t i = 0; i < v.size(); ++i) {
    std::map<int, double> w;
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (old_joints[i][k] >= 0) w[old_joints[i][k]] += 0.5 * old_weights[i][k];
      if (old_joints[mirror[i]][k] >= 0)
        w[twin[old_joints[mirror[i]][k]]] += 0.5 * old_weights[mirror[i]][k];
    }
    // Ties broken by the joint's side-free rank so that twins pick alike.
    KeepLargestInfluences(w, &m->mesh.influence_joints[i], &m->mesh.influence_weights[i],
                          [&](int j) { return -std::min(j, twin[j]); });
  }
}

void SmoothTrunkArmWeights(BodyModel* model, int rings, int rounds) {
  constexpr double kMidlineKeep = 0.07;  // m either side
  const Skeleton& skeleton = Skeleton::Default();
  auto named = [&](int joint, std::initializer_list<std::string_view> parts) {
    if (joint < 0) return false;
    const std::string& name = skeleton.joints()[joint].name;
    return std::any_of(parts.begin(), parts.end(),
                       [&](std::string_view part) { return name.find(part) != std::string::npos; });
  };
  SkinnedMesh& mesh = model->mesh;
  const int n = mesh.num_vertices();
  const std::vector<std::vector<int>> ring = VertexRings(n, model->triangles);
  std::vector<int> region;
  for (int i = 0; i < n; ++i) {
    bool trunk = false, arm = false;
    for (int joint : mesh.influence_joints[i]) {
      trunk |= named(joint, {"pelvis", "spine", "neck"});
      arm |= named(joint, {"shoulder", "elbow"});
    }
    if (trunk && arm) region.push_back(i);
  }
  GrowRegion(ring, rings, &region);
  // Not the chest's and back's middle: an arm's weight there would pull the
  // two sides of the sternum apart as the shoulders narrow.
  std::vector<int> vertices;
  for (int i : region)
    if (!ring[i].empty() && std::abs(mesh.rest_vertices[i].y()) > kMidlineKeep)
      vertices.push_back(i);
  std::vector<std::map<int, double>> w(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kMaxInfluences; ++k)
      if (mesh.influence_joints[i][k] >= 0)
        w[i][mesh.influence_joints[i][k]] += mesh.influence_weights[i][k];
  }
  std::vector<std::map<int, double>> next(n);
  for (int round = 0; round < rounds; ++round) {
    for (int i : vertices) {
      std::map<int, double>& x = next[i];
      x.clear();
      for (const auto& [joint, value] : w[i]) x[joint] += 0.5 * value;
      const double share = 0.5 / static_cast<double>(ring[i].size());
      for (int k : ring[i])
        for (const auto& [joint, value] : w[k]) x[joint] += share * value;
    }
    for (int i : vertices) std::swap(w[i], next[i]);
  }
  for (int i : vertices)
    KeepLargestInfluences(w[i], &mesh.influence_joints[i], &mesh.influence_weights[i]);
}

TemplateBody BuildTemplateBody(const MakeHumanAssets& assets,
                               const std::vector<Eigen::Vector3d>& offsets) {
  const Skeleton& skeleton = Skeleton::Default();
  const ImportedBody imported = ImportMakeHumanBody(assets, skeleton, offsets);
  const RebasedBody rebased =
      RebaseRestPose(skeleton, imported.rest, imported.mesh, MeasurementAPoseDirections());
  TemplateBody raw;
  raw.quads = imported.quads;
  BodyModel& m = raw.model;
  m.rest = rebased.rest;
  m.mesh = rebased.mesh;
  // One vertex in the middle of each quad, four triangles around it: 13,380 + 13,378 vertices.
  for (const auto& q : imported.quads) {
    const int centre = m.mesh.num_vertices();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    std::map<int, double> w;
    for (int c : q) {
      p += 0.25 * m.mesh.rest_vertices[c];
      for (int k = 0; k < kMaxInfluences; ++k) {
        if (m.mesh.influence_joints[c][k] >= 0)
          w[m.mesh.influence_joints[c][k]] += 0.25 * m.mesh.influence_weights[c][k];
      }
    }
    std::array<int, kMaxInfluences> joints;
    std::array<double, kMaxInfluences> weights;
    KeepLargestInfluences(w, &joints, &weights);
    m.mesh.rest_vertices.push_back(p);
    m.mesh.influence_joints.push_back(joints);
    m.mesh.influence_weights.push_back(weights);
    for (int k = 0; k < 4; ++k) m.triangles.push_back({q[k], q[(k + 1) % 4], centre});
  }
  return raw;
}

namespace {

// The body group's triangles of MakeHuman's base mesh (its first vertices).
std::vector<std::array<int, 3>> BaseBodyTriangles(const MakeHumanAssets& assets) {
  const PolygonMesh& obj = assets.base;
  const int group = obj.FindGroup("body");
  std::vector<std::array<int, 3>> triangles;
  for (const PolygonMesh::Face& f : obj.faces) {
    if (f.group != group) continue;
    for (int t = 0; t + 2 < f.num_corners; ++t)
      triangles.push_back({f.positions[0], f.positions[t + 1], f.positions[t + 2]});
  }
  return triangles;
}

}  // namespace

SmoothTemplateBuilder::SmoothTemplateBuilder(const MakeHumanAssets& assets)
    : assets_(assets),
      smoother_(std::vector<Eigen::Vector3d>(assets.base.positions.begin(),
                                             assets.base.positions.begin() + kTemplateBaseVertices),
                BaseBodyTriangles(assets), kTargetSmoothing / kMakeHumanMetres) {}

TemplateBody SmoothTemplateBuilder::Build(std::vector<Eigen::Vector3d> offsets) const {
  const std::vector<Eigen::Vector3d> body(offsets.begin(), offsets.begin() + kTemplateBaseVertices);
  const std::vector<Eigen::Vector3d> smooth = smoother_.Smooth(body);
  std::copy(smooth.begin(), smooth.end(), offsets.begin());
  return BuildTemplateBody(assets_, offsets);
}

std::vector<int> TemplateVertexMirror(const MakeHumanAssets& assets, const TemplateBody& raw) {
  const BodyModel& m = raw.model;
  std::vector<int> vertex_mirror;
  std::vector<Eigen::Vector3d> base;
  for (int i = 0; i < kTemplateBaseVertices; ++i) base.push_back(assets.base.positions[i]);
  std::vector<Eigen::Vector3d> flipped = base;  // MakeHuman mirrors in x; d3p's map mirrors in y
  for (auto& p : flipped) p = Eigen::Vector3d(p.z(), p.x(), p.y());
  vertex_mirror = MirrorVertexMap(flipped, 1e-6);
  vertex_mirror.resize(m.num_vertices(), -1);
  std::map<std::array<int, 4>, int> quad_index;
  for (size_t q = 0; q < raw.quads.size(); ++q) {
    std::array<int, 4> c = raw.quads[q];
    std::sort(c.begin(), c.end());
    quad_index[c] = static_cast<int>(q);
  }
  for (size_t q = 0; q < raw.quads.size(); ++q) {
    std::array<int, 4> c = raw.quads[q];
    for (int& x : c) x = vertex_mirror[x];
    std::sort(c.begin(), c.end());
    const auto it = quad_index.find(c);
    if (it != quad_index.end())
      vertex_mirror[kTemplateBaseVertices + q] = kTemplateBaseVertices + it->second;
  }
  for (size_t i = 0; i < vertex_mirror.size(); ++i) {
    if (vertex_mirror[i] < 0)
      throw Error("build-default: the base mesh is not left/right symmetric at vertex " +
                  std::to_string(i));
  }
  return vertex_mirror;
}

std::map<std::string, std::vector<int>> ReadMakeHumanRulers(const std::filesystem::path& path) {
  const nlohmann::json j = ParseJsonText(ReadTextFile(path), path.string());
  std::map<std::string, std::vector<int>> rulers;
  try {
    for (const auto& r : j.at("measurements"))
      rulers[r.at("name").get<std::string>()] = r.at("vertex_indices").get<std::vector<int>>();
  } catch (const nlohmann::json::exception&) {
    ThrowInputError(path.string(), "measurements",
                    "expected [{\"name\": ..., \"vertex_indices\": [...]}, ...]");
  }
  return rulers;
}

}  // namespace d3p
