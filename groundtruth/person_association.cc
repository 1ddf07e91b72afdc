#include "groundtruth/person_association.h"

#include <algorithm>
#include <limits>

namespace d3p {
namespace {

// The upper median of a short list (the larger middle value of an even
// count, unlike the swap test's median); +∞ when empty.
double UpperMedian(std::vector<double>& values) {
  if (values.empty()) return std::numeric_limits<double>::infinity();
  const auto mid = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

std::vector<PersonHypothesis> FindPeople(const Triangulator& triangulator,
                                         const FrameDetections& frame,
                                         const Joints3dOptions& options) {
  const int num_views = triangulator.num_views();
  const double threshold = options.cross_validation.threshold_px;
  std::vector<PersonHypothesis> candidates;
  for (int a = 0; a < num_views; ++a) {
    for (int b = a + 1; b < num_views; ++b) {
      for (size_t i = 0; i < frame.views[a].size(); ++i) {
        for (size_t j = 0; j < frame.views[b].size(); ++j) {
          // The joints this pair of detections triangulates consistently.
          const Keypoints18& ka = frame.views[a][i];
          const Keypoints18& kb = frame.views[b][j];
          std::array<std::optional<Eigen::Vector3d>, kNumKeypoints> points;
          int joints = 0;
          Eigen::Vector3d sum = Eigen::Vector3d::Zero();
          for (int k = 0; k < kNumKeypoints; ++k) {
            if (!options.Uses(ka[k]) || !options.Uses(kb[k])) continue;
            const ViewRay two[2] = {triangulator.Ray(a, {ka[k].x, ka[k].y}, 1),
                                    triangulator.Ray(b, {kb[k].x, kb[k].y}, 1)};
            const TriangulatedPoint p = triangulator.Linear(two);
            if (!p.ok() || triangulator.ReprojectionError(two[0], p.point) > threshold ||
                triangulator.ReprojectionError(two[1], p.point) > threshold) {
              continue;
            }
            points[k] = p.point;
            sum += p.point;
            ++joints;
          }
          if (joints < options.person.min_joints) continue;
          PersonHypothesis h;
          h.person.assign(num_views, -1);
          h.person[a] = static_cast<int>(i);
          h.person[b] = static_cast<int>(j);
          h.views = 2;
          h.agreeing = 2 * joints;
          h.centre = sum / joints;
          // Each other view: the detection that agrees on most of these joints.
          for (int c = 0; c < num_views; ++c) {
            if (c == a || c == b) continue;
            int best = -1, best_agreeing = 0;
            for (size_t q = 0; q < frame.views[c].size(); ++q) {
              // As detected, or with left and right swapped (repaired later).
              int agreeing = 0, agreeing_swapped = 0;
              for (int k = 0; k < kNumKeypoints; ++k) {
                if (!points[k]) continue;
                const Eigen::Vector2d x = triangulator.Project(c, *points[k]);
                const Keypoint2D& d = frame.views[c][q][k];
                const Keypoint2D& s =
                    frame.views[c][q][SwappedKeypoint(k, kSwapArms | kSwapLegs | kSwapFace)];
                agreeing += options.Uses(d) && (x - Eigen::Vector2d(d.x, d.y)).norm() <= threshold;
                agreeing_swapped +=
                    options.Uses(s) && (x - Eigen::Vector2d(s.x, s.y)).norm() <= threshold;
              }
              agreeing = std::max(agreeing, agreeing_swapped);
              if (agreeing > best_agreeing) {
                best_agreeing = agreeing;
                best = static_cast<int>(q);
              }
            }
            if (best >= 0 && 2 * best_agreeing >= options.person.min_joints) {
              h.person[c] = best;
              ++h.views;
              h.agreeing += best_agreeing;
            }
          }
          candidates.push_back(std::move(h));
        }
      }
    }
  }
  // Best first; then greedily the sets that share no detection with a better one.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const PersonHypothesis& x, const PersonHypothesis& y) {
                     return x.views != y.views ? x.views > y.views : x.agreeing > y.agreeing;
                   });
  std::vector<PersonHypothesis> people;
  std::vector<std::vector<bool>> taken(num_views);
  for (int v = 0; v < num_views; ++v) taken[v].assign(frame.views[v].size(), false);
  for (const PersonHypothesis& h : candidates) {
    bool free = true;
    for (int v = 0; v < num_views; ++v) free &= h.person[v] < 0 || !taken[v][h.person[v]];
    if (!free) continue;
    for (int v = 0; v < num_views; ++v) {
      if (h.person[v] >= 0) taken[v][h.person[v]] = true;
    }
    people.push_back(h);
  }
  return people;
}

int ChooseSubject(const std::vector<PersonHypothesis>& people, const PersonOptions& options) {
  if (people.empty()) return -1;
  if (options.rule == PersonRule::kMostViews) return 0;  // FindPeople sorts them so
  int best = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < people.size(); ++i) {
    const double d = (people[i].centre.head<2>() - options.near_xy).norm();
    if (d < nearest) {
      nearest = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

ProjectedJoints ProjectJoints(const Triangulator& triangulator, int view,
                              const SubjectJoints& subject) {
  ProjectedJoints projected;
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (subject[k] && triangulator.Depth(view, *subject[k]) > 0)
      projected[k] = triangulator.Project(view, *subject[k]);
  }
  return projected;
}

double FollowDistance(const Keypoints18& d, const ProjectedJoints& projected,
                      const Joints3dOptions& options) {
  thread_local std::vector<double> distances, swapped;
  distances.clear();
  swapped.clear();
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (!projected[k]) continue;
    if (options.Uses(d[k]))
      distances.push_back((*projected[k] - Eigen::Vector2d(d[k].x, d[k].y)).norm());
    const Keypoint2D& s = d[SwappedKeypoint(k, kSwapArms | kSwapLegs | kSwapFace)];
    if (options.Uses(s)) swapped.push_back((*projected[k] - Eigen::Vector2d(s.x, s.y)).norm());
  }
  if (distances.size() < 3) return std::numeric_limits<double>::infinity();
  return std::min(UpperMedian(distances), UpperMedian(swapped));
}

std::vector<int> FollowSubject(const Triangulator& triangulator, const FrameDetections& frame,
                               const SubjectJoints& subject, const Joints3dOptions& options) {
  const int num_views = triangulator.num_views();
  std::vector<int> chosen(num_views, -1);
  for (int v = 0; v < num_views; ++v) {
    const ProjectedJoints projected = ProjectJoints(triangulator, v, subject);
    double best = options.person.gate_px;
    for (size_t q = 0; q < frame.views[v].size(); ++q) {
      const double score = FollowDistance(frame.views[v][q], projected, options);
      if (score < best) {
        best = score;
        chosen[v] = static_cast<int>(q);
      }
    }
  }
  return chosen;
}

}  // namespace d3p
