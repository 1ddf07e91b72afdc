#pragma once

// Small files about a body: shape (α, β) and pose (θ) JSON, and the text
// description `d3p body info` prints.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"

namespace d3p {

// {"alpha": [8 numbers], "beta": [28 numbers]} (either may be absent: zeros).
// Fills parameters->alpha and ->beta; throws d3p::Error naming the file and field.
void ReadShapeFile(const std::filesystem::path& path, BodyParameters* parameters);
void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& parameters);
// The same with a "report" member (how the shape was made); readers ignore it.
void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& parameters,
                    const nlohmann::json& report);
// The box a shape from a file must lie in: every α_k and β_k within
// ±max_sigmas of the model's σ_k. kShapeBoxSigmas unless the user asks for
// extreme shapes; kExtremeShapeBoxSigmas is the widest the shape fit searches.
inline constexpr double kShapeBoxSigmas = 5;
inline constexpr double kExtremeShapeBoxSigmas = 10;
void CheckShapeInBox(const BodyModel& model, const BodyParameters& parameters,
                     std::string_view source, double max_sigmas);

// The range of every pose read from a file: the root within ±kCourtHalfSizeM
// of the origin on each axis, its rotation (an axis-angle that winds up as a
// subject turns round and round) within ±kLargestRootTurnRad, every joint
// angle within ±kLargestAngleRad (joint limits are narrower; a pose beyond
// them is clamped and flagged where it is used). Throws naming `source`, the
// DOF and the allowed range.
inline constexpr double kCourtHalfSizeM = 100;
inline constexpr double kLargestRootTurnRad = 1000;
inline constexpr double kLargestAngleRad = 4 * 3.14159265358979323846;
void CheckPoseRange(const PoseVector& pose, std::string_view source, std::string_view field);

// {"pose": [45 numbers]} or a bare array of 45 (radians, metres; docs/body_model.md).
PoseVector ReadPoseFile(const std::filesystem::path& path);

// poses.jsonl: one frame per non-empty line, either a bare array of 45 or
// {"frame": id (string or integer), "pose": [45]}; frames without an id are
// numbered by line ("000000", ...). Ids are unique; poses pass CheckPoseRange.
// Errors name the file and line.
struct PoseFrame {
  std::string frame;
  PoseVector pose = PoseVector::Zero();
};
std::vector<PoseFrame> ReadPosesJsonl(const std::filesystem::path& path);
std::string SerializePoseFrame(const PoseFrame& frame);

// Vertex/face counts, topology checks, charts with UV statistics, the DOF
// table, the α/β tables with 1σ, landmarks and keypoints.
std::string DescribeBodyModel(const BodyModel& model, bool search_self_intersections);

}  // namespace d3p
