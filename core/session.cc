#include "core/session.h"

#include <cmath>
#include <ctime>
#include <set>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/folder_lock.h"
#include "core/json_fields.h"
#include "core/keypoints.h"
#include "core/logging.h"
#include "core/output_folder.h"
#include "core/version.h"

namespace d3p {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr const char* kManifestTag = "d3p.session";
constexpr int kManifestVersion = 1;
// Folders a session may hold, each with per-camera subfolders where noted.
// "truth": what a simulated session (d3p studio simulate) knows to be true.
const std::set<std::string> kKnownEntries = {
    "session.json", "raw",         "images", "calib",   "subject", "keypoints2d",  "masks",
    "alphas",       "groundtruth", "labels", "reports", "truth",   kFolderLockName};
const char* const kPerCameraFolders[] = {"raw",   "images", "keypoints2d",
                                         "masks", "alphas", "labels"};

bool ValidCameraName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  }
  return true;
}
}  // namespace

std::string UtcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

std::string FrameStem(int64_t frame) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%06lld", static_cast<long long>(frame));
  return buffer;
}

bool SessionOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (cameras.empty() && (num_cameras < 1 || num_cameras > 64)) {
    return fail("num_cameras must be between 1 and 64, got " + std::to_string(num_cameras));
  }
  std::set<std::string> seen;
  for (const std::string& name : cameras) {
    if (!ValidCameraName(name))
      return fail("camera name '" + name + "' must be 1-64 letters, digits, '_' or '-'");
    if (!seen.insert(name).second) return fail("camera name '" + name + "' is given twice");
  }
  if (!std::isfinite(frame_rate) || frame_rate <= 0 || frame_rate > 10000) {
    return fail("frame_rate must be in (0, 10000] frames per second, got " +
                FormatDouble(frame_rate));
  }
  if (!id.empty() && id.find_first_of("/\\\n") != std::string::npos) {
    return fail("id must not contain slashes or newlines, got '" + id + "'");
  }
  return true;
}

std::string SessionValidationSummary::BriefReport() const {
  std::string s = ok() ? "session is valid" : "session is INVALID";
  s += " (" + std::to_string(files_checked) + " files checked, " + std::to_string(errors.size()) +
       " errors, " + std::to_string(warnings.size()) + " warnings)\n";
  for (const auto& e : errors) s += "  error: " + e + "\n";
  for (const auto& w : warnings) s += "  warning: " + w + "\n";
  return s;
}

Session Session::Create(const fs::path& root, const SessionOptions& options) {
  std::string why;
  if (!options.Check(&why)) ThrowInputError(root.string(), "session options", why);
  if (fs::exists(root / "session.json")) {
    ThrowInputError((root / "session.json").string(), "", "a session already exists here");
  }
  Session s;
  s.root_ = root;
  s.id_ =
      options.id.empty() ? fs::absolute(root).lexically_normal().filename().string() : options.id;
  if (s.id_.empty()) s.id_ = "session";
  s.created_ = UtcTimestamp();
  s.tool_version_ = kVersion;
  s.frame_rate_ = options.frame_rate;
  s.cameras_ = options.cameras;
  if (s.cameras_.empty()) {
    for (int k = 0; k < options.num_cameras; ++k) s.cameras_.push_back("cam" + std::to_string(k));
  }
  for (const char* folder : {"calib", "subject", "groundtruth", "reports"}) {
    fs::create_directories(root / folder);
  }
  for (const std::string& camera : s.cameras_) fs::create_directories(s.RawDir(camera));
  s.WriteManifest();
  D3P_LOG(kDebug) << "created session '" << s.id_ << "' in " << root.string() << " with "
                  << s.cameras_.size() << " cameras";
  return s;
}

Session Session::Open(const fs::path& root) {
  const fs::path manifest = root / "session.json";
  if (!fs::exists(manifest)) {
    ThrowInputError(manifest.string(), "",
                    "no session manifest here; create one with 'd3p session init'");
  }
  return FromManifestText(root, ReadTextFile(manifest));
}

Session Session::FromManifestText(const fs::path& root, std::string_view text) {
  return FromManifest(root, ParseJsonText(text, (root / "session.json").string()));
}

Session Session::FromManifest(const fs::path& root, const json& doc) {
  const JsonField at{(root / "session.json").string()};
  RequireObject(doc, at);
  const std::string tag = ReadString(RequireMember(doc, "format", at), at["format"]);
  if (tag != kManifestTag)
    at["format"].Fail(std::string("expected \"") + kManifestTag + "\"", &doc["format"]);
  if (ReadInteger(RequireMember(doc, "version", at), at["version"]) != kManifestVersion) {
    at["version"].Fail("unsupported manifest version (this d3p reads version 1)", &doc["version"]);
  }
  Session s;
  s.root_ = root;
  s.id_ = ReadString(RequireMember(doc, "id", at), at["id"]);
  s.created_ = ReadString(RequireMember(doc, "created", at), at["created"]);
  s.tool_version_ = ReadString(RequireMember(doc, "tool_version", at), at["tool_version"]);
  s.frame_rate_ = ReadFiniteDouble(RequireMember(doc, "frame_rate", at), at["frame_rate"]);
  if (s.frame_rate_ <= 0) at["frame_rate"].Fail("must be positive", &doc["frame_rate"]);
  const json& cameras = RequireArray(RequireMember(doc, "cameras", at), at["cameras"]);
  std::set<std::string> seen;
  for (size_t i = 0; i < cameras.size(); ++i) {
    std::string name = ReadString(cameras[i], at["cameras"][i]);
    if (!ValidCameraName(name))
      at["cameras"][i].Fail("camera names are 1-64 letters, digits, '_' or '-'", &cameras[i]);
    if (!seen.insert(name).second) at["cameras"][i].Fail("duplicate camera name", &cameras[i]);
    s.cameras_.push_back(std::move(name));
  }
  if (s.cameras_.empty()) at["cameras"].Fail("a session needs at least one camera");
  const json& history = RequireArray(RequireMember(doc, "history", at), at["history"]);
  for (size_t i = 0; i < history.size(); ++i) {
    const JsonField h = at["history"][i];
    const json& entry = RequireObject(history[i], h);
    CommandRecord record;
    record.command = ReadString(RequireMember(entry, "command", h), h["command"]);
    record.time = ReadString(RequireMember(entry, "time", h), h["time"]);
    record.tool_version = ReadString(RequireMember(entry, "tool_version", h), h["tool_version"]);
    const json& args = RequireArray(RequireMember(entry, "arguments", h), h["arguments"]);
    for (size_t j = 0; j < args.size(); ++j)
      record.arguments.push_back(ReadString(args[j], h["arguments"][j]));
    if (const json* config = FindMember(entry, "config", h)) record.config = *config;
    s.history_.push_back(std::move(record));
  }
  return s;
}

void Session::WriteManifest() const {
  json doc;
  doc["format"] = kManifestTag;
  doc["version"] = kManifestVersion;
  doc["id"] = id_;
  doc["created"] = created_;
  doc["tool_version"] = tool_version_;
  doc["frame_rate"] = frame_rate_;
  doc["cameras"] = cameras_;
  doc["units"] = {{"length", "m"}, {"angle", "rad"}, {"pixel", "px"}, {"measurements", "mm"}};
  doc["history"] = json::array();
  for (const CommandRecord& r : history_) {
    doc["history"].push_back({{"command", r.command},
                              {"arguments", r.arguments},
                              {"config", r.config},
                              {"time", r.time},
                              {"tool_version", r.tool_version}});
  }
  WriteFileAtomic(ManifestPath(), doc.dump(2) + "\n");
}

void Session::RecordCommand(CommandRecord record) {
  if (record.time.empty()) record.time = UtcTimestamp();
  if (record.tool_version.empty()) record.tool_version = kVersion;
  // The history as it is on disk now: a command that recorded since this one opened the
  // session keeps its entry.
  if (fs::exists(ManifestPath())) history_ = Open(root_).history_;
  history_.push_back(std::move(record));
  WriteManifest();
}

fs::path Session::KeypointsPath(const std::string& camera, int64_t frame) const {
  return root_ / "keypoints2d" / camera / (FrameStem(frame) + ".json");
}

fs::path Session::MaskPath(const std::string& camera, int64_t frame) const {
  return root_ / "masks" / camera / (FrameStem(frame) + ".png");
}

SessionValidationSummary Session::Validate(const ProgressCallback& progress) const {
  SessionValidationSummary v;
  const std::set<std::string> known_cameras(cameras_.begin(), cameras_.end());
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root_, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) {
      v.warnings.push_back(entry.path().string() +
                           ": leftover temporary file from an interrupted write");
    } else if (!kKnownEntries.count(name)) {
      v.warnings.push_back(entry.path().string() + ": not part of the session layout");
    }
  }
  for (const std::string& camera : cameras_) {
    if (!fs::is_directory(RawDir(camera)))
      v.warnings.push_back(RawDir(camera).string() + ": missing");
  }
  std::vector<fs::path> keypoint_files;
  for (const char* folder : kPerCameraFolders) {
    if (!fs::is_directory(root_ / folder)) continue;
    for (const auto& entry : fs::directory_iterator(root_ / folder)) {
      const std::string camera = entry.path().filename().string();
      // What d3p writes beside the per-camera folders of an output folder (docs/resume.md).
      const bool metadata =
          !entry.is_directory() &&
          (camera == kFolderLockName || camera == kJournalFileName || camera == "d3p-config.json" ||
           (camera.starts_with("preview_") && camera.ends_with(".png")));
      if (metadata) continue;
      if (!entry.is_directory() || !known_cameras.count(camera)) {
        v.errors.push_back(entry.path().string() + ": '" + camera +
                           "' is not one of the session's cameras");
        continue;
      }
      if (std::string(folder) != "keypoints2d") continue;
      for (const auto& file : fs::directory_iterator(entry.path())) {
        if (file.path().extension() == ".json") keypoint_files.push_back(file.path());
      }
    }
  }
  if (fs::exists(CamerasPath())) {
    ++v.files_checked;
    try {
      const std::vector<Camera> calib = ReadCameras(CamerasPath(), CameraFileFormat::kD3pJson);
      std::set<std::string> calib_names;
      for (const Camera& c : calib) calib_names.insert(c.name);
      if (calib_names != known_cameras) {
        v.errors.push_back(CamerasPath().string() +
                           ": its cameras differ from the manifest's cameras");
      }
    } catch (const Error& e) {
      v.errors.push_back(e.what());
    }
  }
  std::sort(keypoint_files.begin(), keypoint_files.end());
  ProgressReporter reporter(progress, "validate keypoints",
                            static_cast<int64_t>(keypoint_files.size()));
  for (const fs::path& file : keypoint_files) {
    ++v.files_checked;
    try {
      ParseOpenPoseJson(ReadTextFile(file), file.string());
    } catch (const Error& e) {
      v.errors.push_back(e.what());
    }
    reporter.Advance();
  }
  reporter.Finish();
  return v;
}

}  // namespace d3p
