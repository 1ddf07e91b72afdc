#include "model_build/makehuman_import.h"

#include <algorithm>
#include <map>

#include "body/makehuman.h"
#include "core/error.h"
#include "core/file_io.h"

namespace d3p {
namespace {

constexpr int kBodyVertices = 13380;  // hm08: body vertices first, helpers after

// MakeHuman (x left, y up, z forward) → d3p body frame (x forward, y left, z up):
// a cyclic permutation of the axes, so a proper rotation.
Eigen::Vector3d ToBodyFrame(const Eigen::Vector3d& p) {
  return kMakeHumanMetres * Eigen::Vector3d(p.z(), p.x(), p.y());
}

// MakeHuman bones that start a d3p segment; their descendants follow them.
const std::map<std::string, std::string>& BoneTable() {
  static const std::map<std::string, std::string> table = [] {
    std::map<std::string, std::string> t = {{"root", "pelvis"},         {"spine05", "pelvis"},
                                            {"spine04", "spine_lower"}, {"spine03", "spine_lower"},
                                            {"spine02", "spine_upper"}, {"spine01", "spine_upper"},
                                            {"neck01", "neck"}};
    for (const auto& [mh, d3p] :
         std::map<std::string, std::string>{{".L", "left_"}, {".R", "right_"}}) {
      t["pelvis" + mh] = "pelvis";
      t["clavicle" + mh] = d3p + "clavicle";
      t["shoulder01" + mh] = d3p + "clavicle";
      t["upperarm01" + mh] = d3p + "shoulder";
      t["upperarm02" + mh] = d3p + "shoulder";
      t["lowerarm01" + mh] = d3p + "elbow";
      t["lowerarm02" + mh] = d3p + "forearm_twist";
      t["wrist" + mh] = d3p + "wrist";
      t["upperleg01" + mh] = d3p + "hip";
      t["upperleg02" + mh] = d3p + "hip";
      t["lowerleg01" + mh] = d3p + "knee";
      t["lowerleg02" + mh] = d3p + "knee";
      t["foot" + mh] = d3p + "ankle";
    }
    return t;
  }();
  return table;
}

// d3p joint → (MakeHuman bone, head or tail) giving its rest position.
struct JointSource {
  std::string bone;
  bool tail = false;
};
std::map<std::string, JointSource> JointSources() {
  std::map<std::string, JointSource> s = {{"pelvis", {"spine05", false}},
                                          {"spine_lower", {"spine04", false}},
                                          {"spine_upper", {"spine02", false}},
                                          {"neck", {"neck01", false}},
                                          {"head_top", {"head", true}}};
  for (const auto& [mh, d3p] :
       std::map<std::string, std::string>{{".L", "left_"}, {".R", "right_"}}) {
    s[d3p + "clavicle"] = {"clavicle" + mh, false};
    s[d3p + "shoulder"] = {"upperarm01" + mh, false};
    s[d3p + "elbow"] = {"lowerarm01" + mh, false};
    s[d3p + "forearm_twist"] = {"lowerarm01" + mh, false};
    s[d3p + "wrist"] = {"wrist" + mh, false};
    s[d3p + "hand_end"] = {"finger3-3" + mh, true};  // the middle fingertip
    s[d3p + "hip"] = {"upperleg01" + mh, false};
    s[d3p + "knee"] = {"lowerleg01" + mh, false};
    s[d3p + "ankle"] = {"foot" + mh, false};
    s[d3p + "toe"] = {"foot" + mh, true};  // the ball of the foot
  }
  return s;
}

}  // namespace

std::string D3pJointForMakeHumanBone(const MakeHumanRig& rig, int bone) {
  const auto& table = BoneTable();
  for (int b = bone; b >= 0; b = rig.bones[b].parent) {
    const auto it = table.find(rig.bones[b].name);
    if (it != table.end()) return it->second;
  }
  ThrowInputError("default.mhskel", rig.bones[bone].name,
                  "bone has no d3p segment among its ancestors");
}

MakeHumanAssets LoadMakeHumanAssets(const std::filesystem::path& dir) {
  MakeHumanAssets a;
  a.dir = dir;
  a.base = ReadObj(dir / "3dobjs/base.obj");
  const int n_all = static_cast<int>(a.base.positions.size());
  if (n_all < kBodyVertices)
    ThrowInputError((dir / "3dobjs/base.obj").string(), "", "fewer vertices than hm08's body");
  a.rig = ParseMakeHumanSkeleton(ReadTextFile(dir / "rigs/default.mhskel"),
                                 (dir / "rigs/default.mhskel").string(), n_all);
  a.weights = ParseMakeHumanWeights(ReadTextFile(dir / "rigs/default_weights.mhw"),
                                    (dir / "rigs/default_weights.mhw").string(), n_all);
  return a;
}

ImportedBody ImportMakeHumanBody(const std::filesystem::path& dir, const Skeleton& skeleton) {
  return ImportMakeHumanBody(LoadMakeHumanAssets(dir), skeleton);
}

ImportedBody ImportMakeHumanBody(const MakeHumanAssets& assets, const Skeleton& skeleton,
                                 const std::vector<Eigen::Vector3d>& base_offsets) {
  const std::filesystem::path& dir = assets.dir;
  const MakeHumanRig& rig = assets.rig;
  const MakeHumanWeights& weights = assets.weights;
  PolygonMesh obj = assets.base;
  if (!base_offsets.empty()) {
    D3P_REQUIRE(base_offsets.size() == obj.positions.size()) << base_offsets.size() << " offsets";
    for (size_t i = 0; i < base_offsets.size(); ++i) obj.positions[i] += base_offsets[i];
  }
  ImportedBody body;
  // Vertices, with the feet put on the floor.
  double floor = 1e300;
  for (int i = 0; i < kBodyVertices; ++i)
    floor = std::min(floor, ToBodyFrame(obj.positions[i]).z());
  const Eigen::Vector3d lift(0, 0, -floor);
  for (int i = 0; i < kBodyVertices; ++i)
    body.mesh.rest_vertices.push_back(ToBodyFrame(obj.positions[i]) + lift);
  // Triangles of the body group (each quad split along its 0-2 diagonal).
  const int group = obj.FindGroup("body");
  if (group < 0) ThrowInputError((dir / "3dobjs/base.obj").string(), "g body", "missing");
  for (const PolygonMesh::Face& f : obj.faces) {
    if (f.group != group) continue;
    if (f.num_corners == 4)
      body.quads.push_back({f.positions[0], f.positions[1], f.positions[2], f.positions[3]});
    for (int t = 0; t + 2 < f.num_corners; ++t) {
      const int corners[3] = {0, t + 1, t + 2};
      std::array<int, 3> tri;
      std::array<Eigen::Vector2d, 3> uv;
      for (int k = 0; k < 3; ++k) {
        tri[k] = f.positions[corners[k]];
        uv[k] = f.texcoords[corners[k]] >= 0 ? obj.texcoords[f.texcoords[corners[k]]]
                                             : Eigen::Vector2d::Zero();
      }
      body.triangles.push_back(tri);
      body.triangle_uvs.push_back(uv);
    }
  }
  // Rest joints.
  body.rest.joint_positions.assign(skeleton.num_joints(), Eigen::Vector3d::Zero());
  const auto sources = JointSources();
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const auto it = sources.find(skeleton.joint(j).name);
    D3P_REQUIRE(it != sources.end()) << "no MakeHuman source for joint " << skeleton.joint(j).name;
    const int bone = rig.FindBone(it->second.bone);
    if (bone < 0) ThrowInputError("default.mhskel", it->second.bone, "bone missing");
    const std::string& joint = it->second.tail ? rig.bones[bone].tail : rig.bones[bone].head;
    body.rest.joint_positions[j] = ToBodyFrame(rig.JointPosition(joint, obj.positions)) + lift;
  }
  // Weights: sum MakeHuman bones into d3p joints, keep the four largest, renormalise.
  std::vector<std::map<int, double>> per_vertex(kBodyVertices);
  for (const auto& [bone_name, list] : weights) {
    const int bone = rig.FindBone(bone_name);
    if (bone < 0) ThrowInputError("default_weights.mhw", bone_name, "weights for an unknown bone");
    const int joint = skeleton.FindJoint(D3pJointForMakeHumanBone(rig, bone));
    for (const auto& [v, w] : list) {
      if (v < kBodyVertices && w > 0) per_vertex[v][joint] += w;
    }
  }
  body.mesh.influence_joints.resize(kBodyVertices);
  body.mesh.influence_weights.resize(kBodyVertices);
  for (int i = 0; i < kBodyVertices; ++i) {
    if (per_vertex[i].empty())
      ThrowInputError("default_weights.mhw", "vertex " + std::to_string(i), "has no weights");
    body.pruned_influences += KeepLargestInfluences(per_vertex[i], &body.mesh.influence_joints[i],
                                                    &body.mesh.influence_weights[i]);
  }
  return body;
}

}  // namespace d3p
