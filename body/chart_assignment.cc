#include "body/chart_assignment.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "body/body_model.h"
#include "core/error.h"

namespace d3p {
namespace {

enum Part { kTorso, kHead, kUpperArm, kLowerArm, kHand, kUpperLeg, kLowerLeg, kFoot, kNumParts };

Part PartOfJoint(const std::string& name) {
  auto ends = [&](const char* s) {
    return name.size() >= std::strlen(s) &&
           name.compare(name.size() - std::strlen(s), std::string::npos, s) == 0;
  };
  if (name == "neck" || name == "head_top") return kHead;
  if (ends("shoulder")) return kUpperArm;
  if (ends("elbow") || ends("forearm_twist")) return kLowerArm;
  if (ends("wrist") || ends("hand_end")) return kHand;
  if (ends("hip")) return kUpperLeg;
  if (ends("knee")) return kLowerLeg;
  if (ends("ankle") || ends("toe")) return kFoot;
  return kTorso;  // pelvis, spine, clavicles
}

// The chart of a part on the subject's left (y > 0) or centre, front or back.
int LeftChart(Part part, bool front) {
  switch (part) {
    case kTorso:
      return front ? kChartTorsoFront : kChartTorsoBack;
    case kHead:
      return kChartHeadLeft;
    case kUpperArm:
      return front ? kChartLeftUpperArmFront : kChartLeftUpperArmBack;
    case kLowerArm:
      return front ? kChartLeftLowerArmFront : kChartLeftLowerArmBack;
    case kHand:
      return kChartLeftHand;
    case kUpperLeg:
      return front ? kChartLeftUpperLegFront : kChartLeftUpperLegBack;
    case kLowerLeg:
      return front ? kChartLeftLowerLegFront : kChartLeftLowerLegBack;
    case kFoot:
      return kChartLeftFoot;
    default:
      return kChartBackground;
  }
}

Eigen::Vector3d Centroid(const std::vector<Eigen::Vector3d>& v, const std::array<int, 3>& t) {
  return (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
}

}  // namespace

std::vector<std::uint8_t> AssignCharts(const Skeleton& skeleton, const SkeletonRest& rest,
                                       const SkinnedMesh& mesh, const Triangles& triangles,
                                       const std::vector<int>& triangle_mirror) {
  const auto& v = mesh.rest_vertices;
  const int f = static_cast<int>(triangles.size());
  std::vector<Part> joint_part(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j)
    joint_part[j] = PartOfJoint(skeleton.joint(j).name);
  // The part of each triangle: the largest summed weight over its corners.
  std::vector<Part> part(f);
  for (int t = 0; t < f; ++t) {
    std::array<double, kNumParts> score{};
    for (int c : triangles[t]) {
      for (int k = 0; k < kMaxInfluences; ++k) {
        if (mesh.influence_joints[c][k] >= 0)
          score[joint_part[mesh.influence_joints[c][k]]] += mesh.influence_weights[c][k];
      }
    }
    part[t] = static_cast<Part>(std::max_element(score.begin(), score.end()) - score.begin());
  }
  // The torso's front/back divide: the centre of its section, per 1 cm slab.
  std::map<int, std::pair<double, int>> slab;  // z cm → (sum x, count)
  for (int t = 0; t < f; ++t) {
    if (part[t] != kTorso) continue;
    const Eigen::Vector3d c = Centroid(v, triangles[t]);
    auto& s = slab[static_cast<int>(std::floor(c.z() * 100))];
    s.first += c.x();
    s.second += 1;
  }
  auto torso_centre_x = [&](double z) {
    const int key = static_cast<int>(std::floor(z * 100));
    double sum = 0;
    int count = 0;
    for (int k = key - 2; k <= key + 2; ++k) {  // 5 cm window
      const auto it = slab.find(k);
      if (it != slab.end()) {
        sum += it->second.first;
        count += it->second.second;
      }
    }
    return count ? sum / count : 0.0;
  };
  // A limb part's bone, on the left side: joint → child.
  auto bone = [&](Part p) -> std::pair<int, int> {
    const char* name = p == kUpperArm   ? "left_shoulder"
                       : p == kLowerArm ? "left_elbow"
                       : p == kUpperLeg ? "left_hip"
                                        : "left_knee";
    const int j = skeleton.FindJoint(name);
    const int child = p == kLowerArm ? skeleton.FindJoint("left_wrist") : skeleton.joint(j).child;
    return {j, child};
  };
  std::vector<std::uint8_t> chart(f, 0);
  for (int t = 0; t < f; ++t) {
    Eigen::Vector3d c = Centroid(v, triangles[t]);
    c.y() = std::abs(c.y());  // label as if on the left; the right mirrors below
    bool front = false;
    switch (part[t]) {
      case kTorso:
        front = c.x() > torso_centre_x(c.z());
        break;
      case kUpperArm:
      case kLowerArm:
      case kUpperLeg:
      case kLowerLeg: {
        const auto [a, b] = bone(part[t]);
        const Eigen::Vector3d pa = rest.joint_positions[a],
                              d = (rest.joint_positions[b] - pa).normalized();
        front = c.x() > (pa + d * d.dot(c - pa)).x();
        break;
      }
      default:
        break;
    }
    chart[t] = static_cast<std::uint8_t>(LeftChart(part[t], front));
  }
  const auto neighbours = TriangleNeighbours(mesh.num_vertices(), triangles);
  auto mirror_right = [&] {
    for (int t = 0; t < f; ++t) {
      if (Centroid(v, triangles[t]).y() < 0) {
        const int m = triangle_mirror[t];
        if (m >= 0 && Centroid(v, triangles[m]).y() > 0)
          chart[t] = static_cast<std::uint8_t>(FlippedChart(chart[m]));
        else if (chart[t] == kChartHeadLeft)
          chart[t] = kChartHeadRight;
        else
          chart[t] = static_cast<std::uint8_t>(FlippedChart(chart[t]));
      } else if (chart[t] == kChartHeadRight) {
        chart[t] = kChartHeadLeft;
      }
    }
  };
  mirror_right();
  // Merge islands: every connected piece of a chart but its largest joins the
  // neighbouring chart it shares most edges with. Repeat until none is left.
  for (int round = 0; round < 20; ++round) {
    std::vector<int> component(f, -1);
    std::vector<int> size;
    for (int t = 0; t < f; ++t) {
      if (component[t] >= 0) continue;
      const int id = static_cast<int>(size.size());
      size.push_back(0);
      std::vector<int> stack = {t};
      component[t] = id;
      while (!stack.empty()) {
        const int s = stack.back();
        stack.pop_back();
        ++size[id];
        for (int n : neighbours[s]) {
          if (n >= 0 && component[n] < 0 && chart[n] == chart[s]) {
            component[n] = id;
            stack.push_back(n);
          }
        }
      }
    }
    std::array<int, kNumCharts + 1> largest{};
    largest.fill(-1);
    for (int t = 0; t < f; ++t) {
      const int c = chart[t];
      if (largest[c] < 0 || size[component[t]] > size[largest[c]]) largest[c] = component[t];
    }
    bool changed = false;
    std::map<int, std::map<int, int>> votes;  // island → neighbour chart → shared edges
    for (int t = 0; t < f; ++t) {
      if (component[t] == largest[chart[t]]) continue;
      for (int n : neighbours[t]) {
        if (n >= 0 && chart[n] != chart[t]) ++votes[component[t]][chart[n]];
      }
    }
    std::map<int, int> relabel;
    for (const auto& [island, counts] : votes) {
      relabel[island] = std::max_element(counts.begin(), counts.end(), [](auto& a, auto& b) {
                          return a.second < b.second;
                        })->first;
    }
    for (int t = 0; t < f; ++t) {
      if (Centroid(v, triangles[t]).y() < 0) continue;  // the right side follows by mirroring
      const auto it = relabel.find(component[t]);
      if (it != relabel.end()) {
        chart[t] = static_cast<std::uint8_t>(it->second);
        changed = true;
      }
    }
    mirror_right();
    if (!changed) break;
  }
  return chart;
}

}  // namespace d3p
