#pragma once

// Files of the triangulation stage (docs/formats.md):
// - 2D keypoints in: one folder (or COCO JSON file) per camera under a
//   keypoint folder: OpenPose JSON (BODY_25, BODY_25B, COCO-18, HALPE_26) or
//   COCO keypoint JSON per frame, or one COCO keypoint JSON per camera;
// - groundtruth/joints3d.jsonl out (one frame a line) and back in;
// - exports: TRC (OpenSim / Pose2Sim markers, metres, Y up) and CSV.
// Every writer writes atomically; every reader's errors name the file, the
// field and the value. The PNG plot of reprojection error and status over
// time is triangulation_plot.h.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "groundtruth/joints3d.h"

namespace d3p {

struct KeypointFolderOptions {
  // Entries of the keypoint folder that hold one camera each (shell glob;
  // folders of per-frame OpenPose JSON, or COCO JSON files). They are matched
  // to the cameras by name where each camera's name occurs in exactly one
  // entry's name, else in sorted order (then their count must equal the cameras').
  std::string layout = "*";
  std::optional<KeypointLayout> keypoint_layout;  // unset: from each file's keypoint count
};

// Reads every camera's detections; frames are the union of the frame ids
// (OpenPose: the last number in the file name; COCO: image_id), in order;
// a camera without a file for a frame has no detections in it.
std::vector<FrameDetections> ReadKeypointFolder(const std::filesystem::path& folder,
                                                const std::vector<Camera>& cameras,
                                                const KeypointFolderOptions& options = {});

// The camera entries ReadKeypointFolder pairs with `cameras`, in camera order.
std::vector<std::filesystem::path> MatchCameraEntries(const std::filesystem::path& folder,
                                                      const std::vector<Camera>& cameras,
                                                      const std::string& layout);

// joints3d.jsonl: {"frame", "joints": [{"name", "status", "position", "covariance",
// "views", "reprojection_error_px", "geometry"}], "people", "swaps_repaired"} per line.
std::string SerializeJoints3dJsonl(const std::vector<FrameJoints>& frames,
                                   const std::vector<std::string>& camera_names);
std::vector<FrameJoints> ParseJoints3dJsonl(std::string_view text, std::string_view source,
                                            const std::vector<std::string>& camera_names);
void WriteJoints3dJsonl(const std::filesystem::path& path, const std::vector<FrameJoints>& frames,
                        const std::vector<std::string>& camera_names);
std::vector<FrameJoints> ReadJoints3dJsonl(const std::filesystem::path& path,
                                           const std::vector<std::string>& camera_names);

// TRC markers (metres) in OpenSim's Y-up frame, as Pose2Sim writes them:
// (X, Y, Z)_trc = (y, z, x)_world. Missing joints are empty fields.
std::string SerializeTrc(const std::vector<FrameJoints>& frames, double frame_rate,
                         const std::string& file_name);
// CSV: frame, time, then per joint x, y, z (m, world), status and views used.
std::string SerializeJointsCsv(const std::vector<FrameJoints>& frames, double frame_rate);

}  // namespace d3p
