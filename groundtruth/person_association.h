#pragma once

// Picking the subject out of each view's detections. Across views, people
// are found as sets of detections (one per view) whose keypoints triangulate
// consistently; over time, each view's detection nearest the subject's
// reprojected joints follows the subject. Spurious detections (seen in one
// view, or inconsistent) join no set.

#include <array>
#include <optional>
#include <vector>

#include "groundtruth/joints3d.h"

namespace d3p {

struct PersonHypothesis {
  std::vector<int> person;  // per view: the detection's index, −1 for none
  int views = 0;            // views with a detection in the set
  int agreeing = 0;         // joint observations that agree (within the cross-validation threshold)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // mean of the pair-triangulated joints (m)
};

// Every person found in the frame's views, disjoint, best first (most views, then most agreeing
// joints).
std::vector<PersonHypothesis> FindPeople(const Triangulator& triangulator,
                                         const FrameDetections& frame,
                                         const Joints3dOptions& options);

// The subject among `people` by options.person.rule; −1 when empty.
int ChooseSubject(const std::vector<PersonHypothesis>& people, const PersonOptions& options);

using SubjectJoints = std::array<std::optional<Eigen::Vector3d>, kNumKeypoints>;
using ProjectedJoints = std::array<std::optional<Eigen::Vector2d>, kNumKeypoints>;

// The subject's joints in front of view v's camera, projected.
ProjectedJoints ProjectJoints(const Triangulator& triangulator, int view,
                              const SubjectJoints& subject);
// How far a detection lies from the projected joints (px): the upper median
// over the keypoints both have, as detected or with left and right swapped,
// the smaller; +∞ with fewer than 3 keypoints to compare.
double FollowDistance(const Keypoints18& detection, const ProjectedJoints& projected,
                      const Joints3dOptions& options);

// Per view, the detection that follows the subject's last joints (−1 where
// none lies within the gate); left/right swapped detections count as near.
std::vector<int> FollowSubject(const Triangulator& triangulator, const FrameDetections& frame,
                               const SubjectJoints& subject, const Joints3dOptions& options);

}  // namespace d3p
