#pragma once

// Small files about a body: shape (α, β) and pose (θ) JSON, and the text
// description `d3p body info` prints.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "body/body_evaluator.h"
#include "body/body_model.h"

namespace d3p {

// {"alpha": [8 numbers], "beta": [26 numbers]} (either may be absent: zeros).
// Fills parameters->alpha and ->beta; throws d3p::Error naming the file and field.
void ReadShapeFile(const std::filesystem::path& path, BodyParameters* parameters);
void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& parameters);
// The same with a "report" member (how the shape was made); readers ignore it.
void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& parameters,
                    const nlohmann::json& report);
// {"pose": [45 numbers]} or a bare array of 45 (radians, metres; docs/body_model.md).
PoseVector ReadPoseFile(const std::filesystem::path& path);

// poses.jsonl: one frame per non-empty line, either a bare array of 45 or
// {"frame": id (string or integer), "pose": [45]}; frames without an id are
// numbered by line ("000000", ...). Errors name the file and line.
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
