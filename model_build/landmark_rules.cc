#include "model_build/landmark_rules.h"

#include <cmath>

#include "core/error.h"
#include "model_build/template_body.h"

namespace d3p {

std::vector<Landmark> FindTemplateLandmarks(const BodyModel& m,
                                            const std::map<std::string, std::vector<int>>& rulers,
                                            const std::vector<int>& mirror) {
  const Skeleton& skeleton = Skeleton::Default();
  const auto& v = m.mesh.rest_vertices;
  auto joint = [&](const char* name) { return m.rest.joint_positions[skeleton.FindJoint(name)]; };
  auto best = [&](auto&& score, auto&& allowed) {
    int pick = -1;
    double top = -1e300;
    for (int i = 0; i < kTemplateBaseVertices; ++i) {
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
      if (i < kTemplateBaseVertices && v[i].y() > 0 && score(v[i]) > top) {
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
  const int nose = best(
      [](const Eigen::Vector3d& p) { return p.x(); },
      [&](const Eigen::Vector3d& p) { return std::abs(p.y()) < 0.002 && p.z() > neck.z() + 0.05; });
  out.push_back({"nose_tip", nose});
  // Eyes: the front-most skin point 3.2 cm to the side of the nose tip, 3–5 cm above it.
  const Eigen::Vector3d np = v[nose];
  const int eye = best([](const Eigen::Vector3d& p) { return p.x(); },
                       [&](const Eigen::Vector3d& p) {
                         return std::abs(p.y() - 0.032) < 0.004 && p.z() > np.z() + 0.025 &&
                                p.z() < np.z() + 0.05;
                       });
  add_pair("eye", eye);
  // Ears (tragus region): the most lateral head point between eye and nose height, behind the eye.
  const int ear = best([](const Eigen::Vector3d& p) { return p.y(); },
                       [&](const Eigen::Vector3d& p) {
                         return p.z() > np.z() - 0.01 && p.z() < v[eye].z() &&
                                p.x() < v[eye].x() - 0.06 && p.x() > v[eye].x() - 0.14 &&
                                p.z() > neck.z() + 0.08;
                       });
  add_pair("ear", ear);
  // Acromion: the top outer edge of the shoulder (furthest along up and a
  // little out, the arm hanging 45° down), within 8 cm of the shoulder
  // joint and at least 1 cm outside it: the bone's tip lies beyond the
  // joint, and nearer the neck the shoulder's top is a flat ridge along
  // which the highest point wanders as its shape changes.
  const Eigen::Vector3d sh = joint("left_shoulder");
  add_pair("acromion", best([](const Eigen::Vector3d& p) { return 0.5 * p.y() + p.z(); },
                            [&](const Eigen::Vector3d& p) {
                              return std::abs(p.x() - sh.x()) < 0.03 && (p - sh).norm() < 0.08 &&
                                     p.y() > sh.y() + 0.01;
                            }));
  // Radiale: the outer point of the elbow (away from the body in the frontal plane).
  const Eigen::Vector3d el = joint("left_elbow"), wr = joint("left_wrist");
  const Eigen::Vector3d arm = (wr - el).normalized(),
                        out_dir = Eigen::Vector3d(0, -arm.z(), arm.y()).normalized();
  const Eigen::Vector3d lateral = out_dir.y() > 0 ? out_dir : Eigen::Vector3d(-out_dir);
  add_pair("radiale", best([&](const Eigen::Vector3d& p) { return lateral.dot(p - el); },
                           [&](const Eigen::Vector3d& p) {
                             return std::abs(arm.dot(p - el)) < 0.008 && (p - el).norm() < 0.08;
                           }));
  // Stylion (radial styloid): thumb side, which is forward at rest.
  add_pair("stylion", best([](const Eigen::Vector3d& p) { return p.x(); },
                           [&](const Eigen::Vector3d& p) {
                             return std::abs(arm.dot(p - wr)) < 0.006 && (p - wr).norm() < 0.06;
                           }));
  // Cervicale (C7): the back-most midline point at the neck joint's height.
  out.push_back({"cervicale", best([](const Eigen::Vector3d& p) { return -p.x(); },
                                   [&](const Eigen::Vector3d& p) {
                                     return std::abs(p.y()) < 0.002 &&
                                            std::abs(p.z() - neck.z()) < 0.01;
                                   })});
  // Suprasternale: the front midline point at the neck base (lowest of the neck-base front).
  out.push_back({"suprasternale", best([](const Eigen::Vector3d& p) { return p.x(); },
                                       [&](const Eigen::Vector3d& p) {
                                         return std::abs(p.y()) < 0.002 &&
                                                std::abs(p.z() - (neck.z() - 0.01)) < 0.008;
                                       })});
  out.push_back({"head_vertex", best([](const Eigen::Vector3d& p) { return p.z(); },
                                     [](const Eigen::Vector3d&) { return true; })});
  (void)head_top;
  // Trunk landmarks from MakeHuman's own tape loops.
  out.push_back(
      {"bust_point", from_ruler("bust-circ", [](const Eigen::Vector3d& p) { return p.x(); })});
  out.push_back({"omphalion", [&] {
                   // The front-most midline vertex of MakeHuman's waist loop.
                   const auto& loop = rulers.at("waist-circ");
                   int pick = -1;
                   for (int i : loop) {
                     if (v[i].x() > 0 &&
                         (pick < 0 || std::abs(v[i].y()) < std::abs(v[pick].y()) ||
                          (std::abs(v[i].y()) == std::abs(v[pick].y()) && v[i].x() > v[pick].x())))
                       pick = i;
                   }
                   D3P_REQUIRE(pick >= 0) << "waist-circ";
                   return pick;
                 }()});
  out.push_back(
      {"buttock_point", from_ruler("hips-circ", [](const Eigen::Vector3d& p) { return -p.x(); })});
  out.push_back({"crotch", best([](const Eigen::Vector3d& p) { return -p.z(); },
                                [&](const Eigen::Vector3d& p) {
                                  return std::abs(p.y()) < 0.002 && p.z() > knee_z + 0.1;
                                })});
  // Leg landmarks.
  const Eigen::Vector3d hip = joint("left_hip"), knee = joint("left_knee"),
                        ankle = joint("left_ankle");
  add_pair("trochanterion", best([](const Eigen::Vector3d& p) { return p.y(); },
                                 [&](const Eigen::Vector3d& p) {
                                   return std::abs(p.z() - (hip.z() - 0.02)) < 0.01 &&
                                          std::abs(p.x() - hip.x()) < 0.05 && p.y() < 0.25;
                                 }));
  add_pair("mid_patella", best([](const Eigen::Vector3d& p) { return p.x(); },
                               [&](const Eigen::Vector3d& p) {
                                 return std::abs(p.z() - knee.z()) < 0.008 &&
                                        std::abs(p.y() - knee.y()) < 0.03;
                               }));
  add_pair("lateral_malleolus", best([](const Eigen::Vector3d& p) { return p.y(); },
                                     [&](const Eigen::Vector3d& p) {
                                       return std::abs(p.z() - ankle.z()) < 0.01 &&
                                              std::abs(p.x() - ankle.x()) < 0.03;
                                     }));
  add_pair("tenth_rib",
           best([](const Eigen::Vector3d& p) { return p.y(); },
                [&](const Eigen::Vector3d& p) {
                  const double z = 0.5 * (joint("spine_upper").z() + joint("spine_lower").z());
                  return std::abs(p.z() - z) < 0.008 && std::abs(p.y()) < 0.25 && p.y() > 0;
                }));
  return out;
}

std::array<KeypointDefinition, kNumKeypoints> DefineKeypoints(const BodyModel& m) {
  const Skeleton& skeleton = Skeleton::Default();
  std::array<KeypointDefinition, kNumKeypoints> k;
  auto j = [&](const char* name) { return skeleton.FindJoint(name); };
  k[0].vertices = {{m.LandmarkVertex("nose_tip"), 1.0}};
  k[1].joints = {{j("left_shoulder"), 0.5}, {j("right_shoulder"), 0.5}};
  const char* joints[] = {nullptr,       nullptr,         "right_shoulder", "right_elbow",
                          "right_wrist", "left_shoulder", "left_elbow",     "left_wrist",
                          "right_hip",   "right_knee",    "right_ankle",    "left_hip",
                          "left_knee",   "left_ankle"};
  for (int i = 2; i < 14; ++i) k[i].joints = {{j(joints[i]), 1.0}};
  k[14].vertices = {{m.LandmarkVertex("right_eye"), 1.0}};
  k[15].vertices = {{m.LandmarkVertex("left_eye"), 1.0}};
  k[16].vertices = {{m.LandmarkVertex("right_ear"), 1.0}};
  k[17].vertices = {{m.LandmarkVertex("left_ear"), 1.0}};
  return k;
}

}  // namespace d3p
