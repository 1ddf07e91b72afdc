#pragma once

// Exports a body for viewing and use elsewhere (docs/formats.md, "Exports"):
// OBJ with per-corner UVs (`vt`) and one group per chart (`g chart_<1..24>`),
// PLY with per-face chart and UVs, and glTF 2.0 binary (.glb) with the
// skeleton as a node hierarchy, a skin (four joints and weights per vertex)
// and the pose as node rotations, so Blender or a web viewer can pose it.
// Every writer is atomic. Units are metres; OBJ/PLY keep d3p's z-up body
// frame, glTF turns it to glTF's y-up (x forward becomes +z).

#include <filesystem>
#include <string>

#include "body/body_evaluator.h"
#include "body/body_model.h"

namespace d3p {

std::string BodyToObj(const BodyModel& model, const std::vector<Eigen::Vector3d>& vertices);
std::string BodyToPly(const BodyModel& model, const std::vector<Eigen::Vector3d>& vertices);
// The shaped rest mesh bound to the skeleton, posed by node transforms.
std::string BodyToGlb(const BodyModel& model, const BodyParameters& parameters);

// By extension: .obj, .ply (both posed), .glb; throws d3p::Error for others.
void ExportBody(const BodyModel& model, const BodyParameters& parameters,
                const std::filesystem::path& path);

}  // namespace d3p
