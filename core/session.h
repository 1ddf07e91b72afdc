#pragma once

// The session folder (layout: docs/design.md, "Data flow through the
// session folder"; manifest: docs/formats.md): one recording of one actor
// and every result derived from it. Session resolves paths, keeps the manifest
// (session.json) with the history of commands run, and validates the folder.
// Every file is written atomically (WriteFileAtomic).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/progress.h"

namespace d3p {

struct SessionOptions {
  std::string id;                    // default: the folder's name
  int num_cameras = 4;               // cameras named cam0, cam1, ...
  std::vector<std::string> cameras;  // explicit names instead (overrides num_cameras)
  double frame_rate = 50.0;          // frames per second

  bool Check(std::string* why) const;
};

struct CommandRecord {
  std::string command;  // e.g. "cameras convert"
  std::vector<std::string> arguments;
  nlohmann::json config;     // effective configuration
  std::string time;          // UTC, ISO 8601 (filled in when empty)
  std::string tool_version;  // filled in when empty
};

struct SessionValidationSummary {
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
  int files_checked = 0;
  bool ok() const { return errors.empty(); }
  std::string BriefReport() const;
};

class Session {
 public:
  // Creates the folder tree and manifest; throws if a manifest already exists.
  static Session Create(const std::filesystem::path& root, const SessionOptions& options);
  // Opens an existing session; throws naming the field when the manifest is bad.
  static Session Open(const std::filesystem::path& root);
  // Open() on manifest text already read (the folder is not touched).
  static Session FromManifestText(const std::filesystem::path& root, std::string_view text);

  const std::filesystem::path& root() const { return root_; }
  const std::string& id() const { return id_; }
  const std::vector<std::string>& cameras() const { return cameras_; }
  double frame_rate() const { return frame_rate_; }
  const std::vector<CommandRecord>& history() const { return history_; }
  const std::string& created() const { return created_; }

  std::filesystem::path ManifestPath() const { return root_ / "session.json"; }
  std::filesystem::path RawDir(const std::string& camera) const { return root_ / "raw" / camera; }
  std::filesystem::path CamerasPath() const { return root_ / "calib" / "cameras.json"; }
  std::filesystem::path MeasurementsPath() const { return root_ / "subject" / "measurements.json"; }
  std::filesystem::path ShapePath() const { return root_ / "subject" / "shape.json"; }
  std::filesystem::path KeypointsPath(const std::string& camera, int64_t frame) const;
  std::filesystem::path MaskPath(const std::string& camera, int64_t frame) const;
  std::filesystem::path ImagesDir(const std::string& camera) const {
    return root_ / "images" / camera;
  }
  std::filesystem::path AlphasDir(const std::string& camera) const {
    return root_ / "alphas" / camera;
  }
  std::filesystem::path Joints3dPath() const { return root_ / "groundtruth" / "joints3d.jsonl"; }
  std::filesystem::path PosesPath() const { return root_ / "groundtruth" / "poses.jsonl"; }
  std::filesystem::path LabelsDir(const std::string& camera) const {
    return root_ / "labels" / camera;
  }
  std::filesystem::path ReportsDir() const { return root_ / "reports"; }

  // Appends to the history as the manifest on disk holds it now (another
  // command's record since this session was opened is kept) and rewrites
  // the manifest atomically.
  void RecordCommand(CommandRecord record);

  // Checks the manifest, folder names against the cameras, calib/cameras.json
  // and every keypoint file; reports progress over the files checked.
  SessionValidationSummary Validate(const ProgressCallback& progress = {}) const;

 private:
  Session() = default;
  void WriteManifest() const;
  static Session FromManifest(const std::filesystem::path& root, const nlohmann::json& manifest);

  std::filesystem::path root_;
  std::string id_;
  std::string created_;
  std::string tool_version_;
  std::vector<std::string> cameras_;
  double frame_rate_ = 0;
  std::vector<CommandRecord> history_;
};

// Current UTC time as "2026-12-14T03:51:28Z".
std::string UtcTimestamp();

// Frame file stem: six-digit zero-padded frame number.
std::string FrameStem(int64_t frame);

}  // namespace d3p
