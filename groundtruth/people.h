#pragma once

// Every person the views see consistently, each with an id kept across
// frames: the people followed into each frame take their detections
// (nearest first, one person per detection), the detections left form new
// people (FindPeople), and a person found again within a while near where
// it was lost keeps its id. docs/triangulation.md#several-people.

#include <string>
#include <vector>

#include "groundtruth/joints3d.h"

namespace d3p {

struct PeopleOptions {
  // A person lost for at most this many frames (by id) is re-identified when
  // found again within reidentify_m (on the floor) of its last joints' mean.
  int reidentify_frames = 50;
  double reidentify_m = 0.5;
  // People with fewer frames than this in which at least person.min_joints
  // joints have a point are left out (mixed-up detections of several people).
  int min_frames = 10;
  // A person begins, or is found again, only where this many views agree on
  // it (all of them with fewer cameras); followed, two views suffice.
  int min_views_to_begin = 3;

  bool Check(std::string* why) const;
};

struct PersonJoints {
  int id = 0;                       // 1, 2, ... in order of first appearance
  std::vector<FrameJoints> frames;  // from its first frame with a joint to its last
};

// Runs TriangulateSequence's steps for every person; `left_out` counts the
// people dropped by min_frames. Throws as TriangulateSequence.
std::vector<PersonJoints> TriangulatePeople(const std::vector<Camera>& cameras,
                                            const std::vector<FrameDetections>& frames,
                                            const Joints3dOptions& options,
                                            const PeopleOptions& people = {},
                                            const ProgressCallback& progress = {},
                                            int* left_out = nullptr);

}  // namespace d3p
