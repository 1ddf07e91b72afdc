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
  // folders of per-frame OpenPose JSON, or COCO JSON files), paired with the
  // cameras by MatchCameraEntries.
  std::string layout = "*";
  // Unset: as each file names it, else from its keypoint count; 25 keypoints
  // (BODY_25 or BODY_25B) from the geometry of the take's people (LayoutVotes).
  std::optional<KeypointLayout> keypoint_layout;
};

// What reading a keypoint folder found besides the detections.
struct KeypointFolderReport {
  std::string layout;         // the layout(s) used and how they were settled
  int empty_people = 0;       // OpenPose entries with no keypoints, skipped
  int undetected_people = 0;  // people with every confidence 0, skipped
  std::string Describe() const;
};

// How keypoint entries (folders or files) were paired with the cameras.
enum class CameraMatch {
  kByName,         // each camera's name is one entry's name, or a whole token in it
  kBySortedOrder,  // names did not decide: entries in natural order ("cam2" before "cam10")
};
struct CameraEntries {
  std::vector<std::filesystem::path> entries;  // in camera order
  CameraMatch match = CameraMatch::kByName;
  // "cam0 <- a_json, cam1 <- b_json, ...": for the log, and for errors.
  std::string Describe(const std::vector<Camera>& cameras) const;
};

// The entries of `folder` matching the glob `layout`, paired with `cameras`:
// by name where every camera picks exactly one entry (its name without
// extensions, else the one entry holding the name as a whole token, so that
// "cam1" is not found in "cam10_json"); else, where the counts agree, in
// natural order. Throws naming the folder when neither pairs them.
CameraEntries MatchCameraEntries(const std::filesystem::path& folder,
                                 const std::vector<Camera>& cameras, const std::string& layout);

// Reads every camera's detections from the entries MatchCameraEntries pairs
// with them (into `matched`, when given); frames are the union of the frame
// ids (OpenPose: the last number in the file name; COCO: image_id), in order;
// a camera without a file for a frame has no detections in it. Throws naming
// the folder and --keypoint-layout when 25-keypoint detections fit neither
// BODY_25 nor BODY_25B clearly.
std::vector<FrameDetections> ReadKeypointFolder(const std::filesystem::path& folder,
                                                const std::vector<Camera>& cameras,
                                                const KeypointFolderOptions& options = {},
                                                CameraEntries* matched = nullptr,
                                                KeypointFolderReport* report = nullptr);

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
