#include "body/default_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body/anthropometry.h"
#include "body/charts.h"
#include "body/makehuman_import.h"
#include "body/mesh_topology.h"
#include "body/rest_pose.h"
#include "body/shape_space.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"

#ifndef D3P_CONFIGURED_DATA_DIR
#define D3P_CONFIGURED_DATA_DIR ""
#endif

namespace d3p {
namespace {

constexpr int kBaseVertices = 13380;  // hm08's body vertices (0..13379), kept first in the model

// A MakeHuman target as offsets for every base-mesh vertex. Targets stored as
// a one-line relative path are symbolic links checked out as text (git with
// core.symlinks=false); they are followed.
std::vector<Eigen::Vector3d> ReadTarget(const std::filesystem::path& path, int num_vertices) {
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
  for (const VertexOffset& o : ParseMakeHumanTarget(text, p.string(), num_vertices)) offsets[o.vertex] = o.offset;
  return offsets;
}

// The body before proportioning: MakeHuman with targets, A-pose, subdivided.
struct RawBody {
  BodyModel model;  // rest, mesh (weights), triangles; no UVs, charts, basis yet
  std::vector<std::array<int, 4>> quads;
};

// Makes positions, joints and skinning weights exactly mirror-symmetric
// (y → −y) by averaging each with its mirror image (MakeHuman's targets and
// weights are nearly, not exactly, symmetric).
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
      if (old_joints[mirror[i]][k] >= 0) w[twin[old_joints[mirror[i]][k]]] += 0.5 * old_weights[mirror[i]][k];
    }
    // Ties broken by the joint's side-free rank so that twins pick alike.
    KeepLargestInfluences(w, &m->mesh.influence_joints[i], &m->mesh.influence_weights[i],
                          [&](int j) { return -std::min(j, twin[j]); });
  }
}

RawBody BuildRawBody(const MakeHumanAssets& assets, const std::vector<Eigen::Vector3d>& offsets) {
  const Skeleton& skeleton = Skeleton::Default();
  const ImportedBody imported = ImportMakeHumanBody(assets, skeleton, offsets);
  const RebasedBody rebased = RebaseRestPose(skeleton, imported.rest, imported.mesh, MeasurementAPoseDirections());
  RawBody raw;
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
        if (m.mesh.influence_joints[c][k] >= 0) w[m.mesh.influence_joints[c][k]] += 0.25 * m.mesh.influence_weights[c][k];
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

// MakeHuman's measurement rulers (vertex loops), by name.
std::map<std::string, std::vector<int>> ReadRulers(const std::filesystem::path& path) {
  const nlohmann::json j = nlohmann::json::parse(ReadTextFile(path));
  std::map<std::string, std::vector<int>> rulers;
  for (const auto& r : j.at("measurements")) rulers[r.at("name").get<std::string>()] = r.at("vertex_indices").get<std::vector<int>>();
  return rulers;
}

// Landmarks by rules on the rest mesh (base vertices only, so that the ids
// are MakeHuman's). Left-side landmarks; right ones are their mirror images.
std::vector<Landmark> FindLandmarks(const BodyModel& m, const std::map<std::string, std::vector<int>>& rulers,
                                    const std::vector<int>& mirror) {
  const Skeleton& skeleton = Skeleton::Default();
  const auto& v = m.mesh.rest_vertices;
  auto joint = [&](const char* name) { return m.rest.joint_positions[skeleton.FindJoint(name)]; };
  auto best = [&](auto&& score, auto&& allowed) {
    int pick = -1;
    double top = -1e300;
    for (int i = 0; i < kBaseVertices; ++i) {
      if (!allowed(v[i])) continue;
      const double s = score(v[i]);
      if (s > top) {
        top = s;
        pick = i;
      }
    }
    D3P_REQUIRE(pick >= 0) << "landmark rule found no vertex";
    return pick;
  };
  auto from_ruler = [&](const char* ruler, auto&& score) {
    int pick = -1;
    double top = -1e300;
    for (int i : rulers.at(ruler)) {
      if (i < kBaseVertices && v[i].y() > 0 && score(v[i]) > top) {
        top = score(v[i]);
        pick = i;
      }
    }
    D3P_REQUIRE(pick >= 0) << ruler;
    return pick;
  };
  std::vector<Landmark> out;
  auto add_pair = [&](const std::string& name, int left) {
    out.push_back({"left_" + name, left});
    out.push_back({"right_" + name, mirror[left]});
  };
  const Eigen::Vector3d neck = joint("neck"), head_top = joint("head_top");
  const double knee_z = joint("left_knee").z();
  const int nose = best([](const Eigen::Vector3d& p) { return p.x(); },
                        [&](const Eigen::Vector3d& p) { return std::abs(p.y()) < 0.002 && p.z() > neck.z() + 0.05; });
  out.push_back({"nose_tip", nose});
  // Eyes: the front-most skin point 3.2 cm to the side of the nose tip, 3–5 cm above it.
  const Eigen::Vector3d np = v[nose];
  const int eye = best([](const Eigen::Vector3d& p) { return p.x(); },
                       [&](const Eigen::Vector3d& p) {
                         return std::abs(p.y() - 0.032) < 0.004 && p.z() > np.z() + 0.025 && p.z() < np.z() + 0.05;
                       });
  add_pair("eye", eye);
  // Ears (tragus region): the most lateral head point between eye and nose height, behind the eye.
  const int ear = best([](const Eigen::Vector3d& p) { return p.y(); },
                       [&](const Eigen::Vector3d& p) {
                         return p.z() > np.z() - 0.01 && p.z() < v[eye].z() && p.x() < v[eye].x() - 0.06 && p.x() > v[eye].x() - 0.14 &&
                                p.z() > neck.z() + 0.08;
                       });
  add_pair("ear", ear);
  // Acromion: the top outer edge of the shoulder (furthest along up and a little out,
  // the arm hanging 45° down), within 8 cm of the shoulder joint.
  const Eigen::Vector3d sh = joint("left_shoulder");
  add_pair("acromion", best([](const Eigen::Vector3d& p) { return 0.5 * p.y() + p.z(); },
                            [&](const Eigen::Vector3d& p) { return std::abs(p.x() - sh.x()) < 0.03 && (p - sh).norm() < 0.08; }));
  // Radiale: the outer point of the elbow (away from the body in the frontal plane).
  const Eigen::Vector3d el = joint("left_elbow"), wr = joint("left_wrist");
  const Eigen::Vector3d arm = (wr - el).normalized(), out_dir = Eigen::Vector3d(0, -arm.z(), arm.y()).normalized();
  const Eigen::Vector3d lateral = out_dir.y() > 0 ? out_dir : Eigen::Vector3d(-out_dir);
  add_pair("radiale", best([&](const Eigen::Vector3d& p) { return lateral.dot(p - el); },
                           [&](const Eigen::Vector3d& p) { return std::abs(arm.dot(p - el)) < 0.008 && (p - el).norm() < 0.08; }));
  // Stylion (radial styloid): thumb side, which is forward at rest.
  add_pair("stylion", best([](const Eigen::Vector3d& p) { return p.x(); },
                           [&](const Eigen::Vector3d& p) { return std::abs(arm.dot(p - wr)) < 0.006 && (p - wr).norm() < 0.06; }));
  // Cervicale (C7): the back-most midline point at the neck joint's height.
  out.push_back({"cervicale", best([](const Eigen::Vector3d& p) { return -p.x(); },
                                   [&](const Eigen::Vector3d& p) { return std::abs(p.y()) < 0.002 && std::abs(p.z() - neck.z()) < 0.01; })});
  // Suprasternale: the front midline point at the neck base (lowest of the neck-base front).
  out.push_back({"suprasternale", best([](const Eigen::Vector3d& p) { return p.x(); },
                                       [&](const Eigen::Vector3d& p) { return std::abs(p.y()) < 0.002 && std::abs(p.z() - (neck.z() - 0.01)) < 0.008; })});
  out.push_back({"head_vertex", best([](const Eigen::Vector3d& p) { return p.z(); }, [](const Eigen::Vector3d&) { return true; })});
  (void)head_top;
  // Trunk landmarks from MakeHuman's own tape loops.
  out.push_back({"bust_point", from_ruler("bust-circ", [](const Eigen::Vector3d& p) { return p.x(); })});
  out.push_back({"omphalion", [&] {
                   // The front-most midline vertex of MakeHuman's waist loop.
                   const auto& loop = rulers.at("waist-circ");
                   int pick = -1;
                   for (int i : loop) {
                     if (v[i].x() > 0 && (pick < 0 || std::abs(v[i].y()) < std::abs(v[pick].y()) ||
                                          (std::abs(v[i].y()) == std::abs(v[pick].y()) && v[i].x() > v[pick].x()))) pick = i;
                   }
                   D3P_REQUIRE(pick >= 0) << "waist-circ";
                   return pick;
                 }()});
  out.push_back({"buttock_point", from_ruler("hips-circ", [](const Eigen::Vector3d& p) { return -p.x(); })});
  out.push_back({"crotch", best([](const Eigen::Vector3d& p) { return -p.z(); },
                                [&](const Eigen::Vector3d& p) { return std::abs(p.y()) < 0.002 && p.z() > knee_z + 0.1; })});
  // Leg landmarks.
  const Eigen::Vector3d hip = joint("left_hip"), knee = joint("left_knee"), ankle = joint("left_ankle");
  add_pair("trochanterion", best([](const Eigen::Vector3d& p) { return p.y(); },
                                 [&](const Eigen::Vector3d& p) { return std::abs(p.z() - (hip.z() - 0.02)) < 0.01 && std::abs(p.x() - hip.x()) < 0.05 && p.y() < 0.25; }));
  add_pair("mid_patella", best([](const Eigen::Vector3d& p) { return p.x(); },
                               [&](const Eigen::Vector3d& p) { return std::abs(p.z() - knee.z()) < 0.008 && std::abs(p.y() - knee.y()) < 0.03; }));
  add_pair("lateral_malleolus", best([](const Eigen::Vector3d& p) { return p.y(); },
                                     [&](const Eigen::Vector3d& p) { return std::abs(p.z() - ankle.z()) < 0.01 && std::abs(p.x() - ankle.x()) < 0.03; }));
  add_pair("tenth_rib", best([](const Eigen::Vector3d& p) { return p.y(); },
                             [&](const Eigen::Vector3d& p) {
                               const double z = 0.5 * (joint("spine_upper").z() + joint("spine_lower").z());
                               return std::abs(p.z() - z) < 0.008 && std::abs(p.y()) < 0.25 && p.y() > 0;
                             }));
  return out;
}


// Keypoints: joints, the shoulder midpoint for the neck, and face landmarks.
std::array<KeypointDefinition, kNumKeypoints> DefineKeypoints(const BodyModel& m) {
  const Skeleton& skeleton = Skeleton::Default();
  std::array<KeypointDefinition, kNumKeypoints> k;
  auto j = [&](const char* name) { return skeleton.FindJoint(name); };
  k[0].vertices = {{m.LandmarkVertex("nose_tip"), 1.0}};
  k[1].joints = {{j("left_shoulder"), 0.5}, {j("right_shoulder"), 0.5}};
  const char* joints[] = {nullptr, nullptr, "right_shoulder", "right_elbow", "right_wrist", "left_shoulder", "left_elbow",
                          "left_wrist", "right_hip", "right_knee", "right_ankle", "left_hip", "left_knee", "left_ankle"};
  for (int i = 2; i < 14; ++i) k[i].joints = {{j(joints[i]), 1.0}};
  k[14].vertices = {{m.LandmarkVertex("right_eye"), 1.0}};
  k[15].vertices = {{m.LandmarkVertex("left_eye"), 1.0}};
  k[16].vertices = {{m.LandmarkVertex("right_ear"), 1.0}};
  k[17].vertices = {{m.LandmarkVertex("left_ear"), 1.0}};
  return k;
}

// 1σ of each α and β from the ANSUR II spread of a matching measurement
// (pooled over both sexes): α as a relative length, β in its own units
// (0.1 relative per unit for scalings); directions without a matching
// survey column keep the σ their table gives (1, or 0.5 for the slab shifts).
void SetShapeSigmas(BodyModel* m, const std::filesystem::path& male, const std::filesystem::path& female) {
  const std::vector<std::string> columns = {"stature", "acromialheight", "crotchheight", "biacromialbreadth", "acromionradialelength",
                                            "radialestylionlength", "kneeheightmidpatella", "tragiontopofhead",
                                            "chestbreadth", "chestdepth", "waistbreadth", "waistdepth", "hipbreadth", "buttockdepth",
                                            "neckcircumference", "neckcircumferencebase", "bicepscircumferenceflexed",
                                            "thighcircumference", "lowerthighcircumference", "calfcircumference", "anklecircumference",
                                            "headcircumference", "footlength", "shouldercircumference", "buttockcircumference"};
  const auto mean = AnsurPooledMeans({male, female}, columns);
  // Each file read once per percentile, for every column at once.
  const auto p16m = AnsurPercentiles(male, columns, 15.87), p84m = AnsurPercentiles(male, columns, 84.13);
  const auto p16f = AnsurPercentiles(female, columns, 15.87), p84f = AnsurPercentiles(female, columns, 84.13);
  auto cv = [&](const std::string& c) {
    // Half the 16–84 range of each sex, averaged: the within-sex spread, relative to the pooled mean.
    return 0.25 * ((p84m.at(c) - p16m.at(c)) + (p84f.at(c) - p16f.at(c))) / mean.at(c);
  };
  const double overall = cv("stature");
  auto part = [&](double c) { return std::sqrt(std::max(c * c - overall * overall, 0.0004)); };
  const double a[kNumBoneScales] = {overall, part(cv("acromialheight")), part(cv("tragiontopofhead")), part(cv("biacromialbreadth")),
                                    part(cv("acromionradialelength")), part(cv("radialestylionlength")), part(cv("crotchheight")),
                                    part(cv("kneeheightmidpatella"))};
  for (int k = 0; k < kNumBoneScales; ++k) m->alpha[k].sigma = a[k];
  const char* beta_columns[kNumShapeOffsets] = {"chestbreadth", "chestdepth", nullptr, nullptr, "waistbreadth", "waistdepth", nullptr,
                                                "hipbreadth", "buttockdepth", nullptr, nullptr, nullptr, "neckcircumference",
                                                "neckcircumferencebase", "shouldercircumference", "bicepscircumferenceflexed",
                                                nullptr, nullptr, "thighcircumference", "lowerthighcircumference", nullptr,
                                                "calfcircumference", "anklecircumference", "headcircumference", nullptr, "footlength"};
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (beta_columns[k]) m->beta[k].sigma = cv(beta_columns[k]) / 0.10;  // else the direction's own (shape_space.cc)
  }
}

// Bakes α, β into the rest mesh and joints, feet back on the floor.
void Bake(BodyModel* m, const BoneScaleVector& alpha, const ShapeOffsetVector& beta) {
  SkinningEvaluator e(Skeleton::Default(), m->rest, m->mesh);
  e.Evaluate(PoseVector::Zero(), alpha, beta);
  double floor = 1e300;
  for (const auto& p : e.vertices()) floor = std::min(floor, p.z());
  const Eigen::Vector3d lift(0, 0, -floor);
  for (int i = 0; i < m->num_vertices(); ++i) m->mesh.rest_vertices[i] = e.vertices()[i] + lift;
  for (int j = 0; j < Skeleton::Default().num_joints(); ++j) m->rest.joint_positions[j] = e.kinematics().JointPosition(j) + lift;
}

// Bake, then make the body exactly symmetric again and smooth apart what
// the bake pressed into itself (MakeHuman's mixed sex targets press some
// toes into each other).
void BakeSymmetric(BodyModel* m, const BoneScaleVector& alpha, const ShapeOffsetVector& beta, const std::vector<int>& vertex_mirror) {
  Bake(m, alpha, beta);
  Symmetrize(m, vertex_mirror);  // removes rounding differences between the sides
  const auto left = RelaxSelfIntersections(&m->mesh.rest_vertices, m->triangles);
  if (!left.empty()) throw Error("build-default: " + std::to_string(left.size()) + " self-intersections remain at rest");
  Symmetrize(m, vertex_mirror);
}

const std::vector<std::string>& ProportionColumns() {
  static const std::vector<std::string> c = {"stature", "crotchheight", "acromialheight", "biacromialbreadth",
                                             "sleeveoutseam", "chestcircumference", "waistcircumference", "buttockcircumference"};
  return c;
}

}  // namespace

BodyModel BuildDefaultBodyModel(const DefaultModelOptions& options, DefaultModelReport* report) {
  DefaultModelReport local;
  DefaultModelReport& r = report ? *report : local;
  const std::filesystem::path mh = options.data_dir / "makehuman", ansur = options.data_dir / "ansur2";
  const auto [male_csv, female_csv] = AnsurSharedFiles(ansur);
  for (const auto& p : {mh / "3dobjs/base.obj", male_csv, female_csv}) {
    if (!std::filesystem::exists(p)) throw Error("build-default: missing " + p.string() + " (the shared data folder is " + options.data_dir.string() + ")");
  }
  ProgressReporter progress(options.progress, "build default body model", options.centre ? 7 : 6);
  auto step = [&](const std::string& line) {
    r.log.push_back(line);
    D3P_LOG(kDebug) << line;
    progress.Advance();
  };
  // 1. Targets: the population's mean, from ANSUR II.
  int male = 0, female = 0;
  AnsurPooledMeans({male_csv}, {"stature"}, &male);
  AnsurPooledMeans({female_csv}, {"stature"}, &female);
  r.targets_mm = AnsurPooledMeans({male_csv, female_csv}, ProportionColumns(), &r.ansur_subjects);
  r.male_share = static_cast<double>(male) / (male + female);
  step("ANSUR II: " + std::to_string(male) + " men, " + std::to_string(female) + " women");
  // 2. MakeHuman at the population's sex ratio: base + share · (caucasian male) + (1 − share) · (female),
  //    plus a weight-target amount fitted below.
  const MakeHumanAssets assets = LoadMakeHumanAssets(mh);
  const int nb = static_cast<int>(assets.base.positions.size());
  const std::filesystem::path macro = mh / "targets/macrodetails";
  const auto sex_m = ReadTarget(macro / "caucasian-male-young.target", nb), sex_f = ReadTarget(macro / "caucasian-female-young.target", nb);
  const auto heavy_m = ReadTarget(macro / "universal-male-young-averagemuscle-maxweight.target", nb);
  const auto heavy_f = ReadTarget(macro / "universal-female-young-averagemuscle-maxweight.target", nb);
  // The weight targets swell the toes into each other; feet keep their shape.
  std::vector<double> foot(nb, 0.0);
  for (const auto& [bone_name, list] : assets.weights) {
    const int bone = assets.rig.FindBone(bone_name);
    if (bone < 0) continue;
    const std::string joint = D3pJointForMakeHumanBone(assets.rig, bone);
    if (!joint.ends_with("ankle") && !joint.ends_with("toe")) continue;
    for (const auto& [vertex, w] : list) foot[vertex] += w;
  }
  auto offsets_for = [&](double weight) {
    std::vector<Eigen::Vector3d> o(nb);
    for (int i = 0; i < nb; ++i) {
      const double w = weight * (1 - std::min(foot[i], 1.0));
      o[i] = r.male_share * (sex_m[i] + w * heavy_m[i]) + (1 - r.male_share) * (sex_f[i] + w * heavy_f[i]);
    }
    return o;
  };
  const auto rulers = ReadRulers(mh / "measurement_rulers.json");
  RawBody raw = BuildRawBody(assets, offsets_for(0));
  BodyModel& m = raw.model;
  // The base mesh is exactly symmetric; MakeHuman's targets are nearly so. The
  // mirror map comes from the base mesh, and the body is made exactly symmetric.
  std::vector<int> vertex_mirror;
  {
    std::vector<Eigen::Vector3d> base;
    for (int i = 0; i < kBaseVertices; ++i) base.push_back(assets.base.positions[i]);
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
      if (it != quad_index.end()) vertex_mirror[kBaseVertices + q] = kBaseVertices + it->second;
    }
    for (size_t i = 0; i < vertex_mirror.size(); ++i) {
      if (vertex_mirror[i] < 0) throw Error("build-default: the base mesh is not left/right symmetric at vertex " + std::to_string(i));
    }
  }
  const std::vector<int> triangle_mirror = MirrorTriangleMap(m.triangles, vertex_mirror);
  Symmetrize(&m, vertex_mirror);
  m.triangle_charts = AssignCharts(Skeleton::Default(), m.rest, m.mesh, m.triangles, triangle_mirror);
  m.landmarks = FindLandmarks(m, rulers, vertex_mirror);
  step("MakeHuman mixed, A-pose, " + std::to_string(m.num_vertices()) + " vertices, charts and landmarks");
  // 3. The weight-target amount that best matches the three trunk girths (golden section on [0, 1]).
  auto girth_error = [&](double weight) {
    BodyModel trial = BuildRawBody(assets, offsets_for(weight)).model;
    Symmetrize(&trial, vertex_mirror);
    trial.triangle_charts = m.triangle_charts;
    trial.landmarks = m.landmarks;
    const auto got = ProportionMeasurements(trial, trial.mesh.rest_vertices);
    double e = 0;
    for (const char* c : {"chestcircumference", "waistcircumference", "buttockcircumference"}) {
      e += std::pow(got.at(c) / r.targets_mm.at(c) - 1, 2);
    }
    return e;
  };
  double lo = 0, hi = 1;
  const double g = (std::sqrt(5.0) - 1) / 2;
  // Each step keeps one interior point and its value: one new evaluation per step.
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
  r.weight_target = 0.5 * (lo + hi);
  {
    BodyModel fitted = BuildRawBody(assets, offsets_for(r.weight_target)).model;
    Symmetrize(&fitted, vertex_mirror);
    fitted.triangle_charts = m.triangle_charts;
    fitted.landmarks = m.landmarks;
    m = std::move(fitted);
  }
  step("weight target " + FormatDouble(r.weight_target));
  // 4. β directions and the α/β that meet the eight means exactly (Gauss–Newton, numeric Jacobian).
  // Until the centring is baked in, the template's directions (shape_space.h).
  m.alpha = AlphaParameterTable();
  m.beta = BetaParameterTable(ShapeDirections::kCentring);
  m.mesh.shape_basis = BuildShapeBasis(m, ShapeDirections::kCentring);
  const int kChest[] = {0, 1}, kWaist[] = {4, 5}, kHips[] = {7, 8};
  auto unpack = [&](const Eigen::VectorXd& x, BoneScaleVector* a, ShapeOffsetVector* b) {
    a->setZero();
    b->setZero();
    // No overall scale: it would trade off against the groups.
    (*a)[1] = x[0];
    (*a)[2] = x[1];
    (*a)[3] = x[2];
    (*a)[4] = (*a)[5] = x[3];
    (*a)[6] = (*a)[7] = x[4];
    for (int k : kChest) (*b)[k] = x[5];
    for (int k : kWaist) (*b)[k] = x[6];
    for (int k : kHips) (*b)[k] = x[7];
  };
  SkinningEvaluator evaluator(Skeleton::Default(), m.rest, m.mesh);
  auto residual = [&](const Eigen::VectorXd& x) {
    BoneScaleVector a;
    ShapeOffsetVector b;
    unpack(x, &a, &b);
    evaluator.Evaluate(PoseVector::Zero(), a, b);
    const auto got = ProportionMeasurements(m, evaluator.vertices());
    Eigen::VectorXd res(ProportionColumns().size());
    for (size_t i = 0; i < ProportionColumns().size(); ++i) res[i] = got.at(ProportionColumns()[i]) / r.targets_mm.at(ProportionColumns()[i]) - 1;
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
    const Eigen::MatrixXd jtj = jac.transpose() * jac + 1e-6 * Eigen::MatrixXd::Identity(x.size(), x.size());
    x -= jtj.ldlt().solve(jac.transpose() * f0);
  }
  {
    BoneScaleVector a;
    ShapeOffsetVector b;
    unpack(x, &a, &b);
    BakeSymmetric(&m, a, b, vertex_mirror);
    std::ostringstream s;
    s << "proportioned: alpha " << a.transpose() << ", beta chest/waist/hips " << x[5] << " " << x[6] << " " << x[7];
    step(s.str());
  }
  // 5. The β basis again, on the proportioned body; 1σ sizes; the centre
  //    baked in (then the basis once more, on the centred body); UVs; keypoints.
  m.mesh.shape_basis = BuildShapeBasis(m, ShapeDirections::kCentring);
  SetShapeSigmas(&m, male_csv, female_csv);
  for (int round = 0; options.centre && round < options.centre_rounds; ++round) {
    const BodyParameters c = options.centre(m);
    r.centre.alpha += c.alpha;  // small steps: their sum is what was baked in, to first order
    r.centre.beta += c.beta;
    BakeSymmetric(&m, c.alpha, c.beta, vertex_mirror);
    m.mesh.shape_basis = BuildShapeBasis(m, ShapeDirections::kCentring);
    std::ostringstream s;
    s << "centred (round " << round + 1 << "): alpha " << c.alpha.transpose() << ", beta " << c.beta.transpose();
    r.log.push_back(s.str());
    D3P_LOG(kDebug) << s.str();
  }
  // Then the shape space's: the centring's stand-in gives way.
  const auto shapes = BetaParameterTable();
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    if (m.beta[k].name != shapes[k].name) m.beta[k] = shapes[k];
  }
  m.mesh.shape_basis = BuildShapeBasis(m);
  if (options.centre) step("centred on the population");
  std::vector<ChartUvStats> stats;
  m.corner_uvs = ParameterizeCharts(m.mesh.rest_vertices, m.triangles, m.triangle_charts, vertex_mirror, triangle_mirror, &stats);
  step("charts flattened");
  m.keypoints = DefineKeypoints(m);
  r.model_mm = ProportionMeasurements(m, m.mesh.rest_vertices);
  m.name = "d3p-default";
  m.provenance = "d3p body build-default (deterministic" + std::string(options.centre ? "; the centring's shape fit is seeded" : ", no random choices") +
                 ") from MakeHuman 1.x CC0 hm08 base mesh, default skeleton weights and macro targets, and the ANSUR II pooled means of " +
                 std::to_string(r.ansur_subjects) + " subjects (shared 2/3 split); male share " + FormatDouble(r.male_share) +
                 ", weight target " + FormatDouble(r.weight_target) +
                 (options.centre ? "; centred on the shape fit to the means of all 44 tape measurements (" + std::to_string(options.centre_rounds) + " rounds)" : "");
  std::string why;
  if (!m.Check(&why)) throw Error("build-default produced an invalid model: " + why);
  step("done");
  progress.Finish();
  return m;
}

std::filesystem::path ConfiguredDataDir() {
  if (const char* env = std::getenv("D3P_DATA_DIR"); env && *env) return env;
  return D3P_CONFIGURED_DATA_DIR;
}

std::filesystem::path InstalledSharePath(std::string_view file) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return std::filesystem::path("share/d3p") / file;
  return exe.parent_path().parent_path() / "share/d3p" / file;
}

std::filesystem::path DefaultBodyModelPath() {
  if (const char* env = std::getenv("D3P_BODY_MODEL"); env && *env) return env;
  return InstalledSharePath("default_body.d3pbody");
}

BodyModel LoadDefaultBodyModel() {
  const std::filesystem::path path = DefaultBodyModelPath();
  if (!std::filesystem::exists(path)) {
    throw Error("no body model: " + path.string() + " does not exist; pass --model, set D3P_BODY_MODEL, or run 'd3p body build-default -o " +
                path.string() + "' (it needs the shared data: makehuman/ and ansur2/)");
  }
  return ReadBodyModel(path);
}

BodyModel LoadBodyModel(const std::filesystem::path& path) {
  return path.empty() ? LoadDefaultBodyModel() : ReadBodyModel(path);
}

}  // namespace d3p
