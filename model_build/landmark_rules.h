#pragma once

// Landmarks and keypoints of the template body, found by rules on its rest
// mesh (docs/body_model.md, "Landmarks"): face, shoulder, arm, trunk and leg
// points the measurements and the COCO-18 keypoints are defined on.

#include <array>
#include <map>
#include <string>
#include <vector>

#include "body/body_model.h"

namespace d3p {

// Left-side landmarks by rules on the rest mesh (base vertices only, so that
// the ids are MakeHuman's), the right ones their mirror images; `rulers` are
// MakeHuman's measurement loops (the trunk's landmarks come from them).
std::vector<Landmark> FindTemplateLandmarks(const BodyModel& model,
                                            const std::map<std::string, std::vector<int>>& rulers,
                                            const std::vector<int>& vertex_mirror);

// The 18 keypoints: joints, the shoulder midpoint for the neck, and face
// landmarks (nose tip, eyes, ears).
std::array<KeypointDefinition, kNumKeypoints> DefineKeypoints(const BodyModel& model);

}  // namespace d3p
