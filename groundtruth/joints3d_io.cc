#include "groundtruth/joints3d_io.h"

#include <fnmatch.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"

namespace d3p {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The last run of digits in a file name's stem ("cam1_000000000012_keypoints" → 12).
std::optional<int64_t> FrameNumberOf(const fs::path& file) {
  const std::string stem = file.stem().string();
  size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end || end - begin > 18) return std::nullopt;
  return std::stoll(stem.substr(begin, end - begin));
}

// One file's people, in the layout it was read in.
struct RawDetections {
  std::vector<PersonKeypoints> people;
  KeypointLayout layout = KeypointLayout::kCoco17;
  bool layout_decided = true;
};

// One camera's detections by frame, before the layout is settled.
std::map<int64_t, RawDetections> ReadCameraEntry(const fs::path& entry,
                                                 const KeypointFolderOptions& options,
                                                 KeypointFolderReport* report) {
  std::map<int64_t, RawDetections> frames;
  auto add_coco = [&](const CocoImageKeypoints& image) {
    RawDetections& raw = frames[image.image_id];
    raw.people.insert(raw.people.end(), image.people.begin(), image.people.end());
  };
  if (fs::is_directory(entry)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(entry)) {
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      const std::optional<int64_t> frame = FrameNumberOf(file);
      if (!frame)
        ThrowInputError(file.string(), "file name", "holds no frame number",
                        file.filename().string());
      if (frames.count(*frame))
        ThrowInputError(file.string(), "file name",
                        "frame " + std::to_string(*frame) + " appears twice in " + entry.string(),
                        file.filename().string());
      // OpenPose ({"people": ...}), else COCO keypoints for this one frame.
      const std::string text = ReadTextFile(file);
      const json doc = ParseJsonText(text, file.string());
      if (!doc.is_object() || doc.contains("people")) {
        OpenPoseFrame parsed = ParseOpenPoseJson(text, file.string(), options.keypoint_layout);
        report->empty_people += parsed.empty_people;
        report->undetected_people += parsed.undetected_people;
        RawDetections& raw = frames[*frame];
        raw.people = std::move(parsed.people);
        raw.layout = parsed.layout;
        raw.layout_decided = parsed.layout_decided;
      } else {
        frames[*frame];
        for (const CocoImageKeypoints& image : ParseCocoKeypointsJson(text, file.string()))
          add_coco(image);
      }
    }
    if (files.empty())
      ThrowInputError(entry.string(), "folder", "holds no .json keypoint files", entry.string());
  } else if (entry.extension() == ".json") {
    for (const CocoImageKeypoints& image :
         ParseCocoKeypointsJson(ReadTextFile(entry), entry.string()))
      add_coco(image);
  } else {
    ThrowInputError(entry.string(), "entry",
                    "is neither a folder of OpenPose JSON nor a COCO .json file",
                    entry.filename().string());
  }
  return frames;
}

}  // namespace

namespace {

bool IsAlphanumeric(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }

// `name` in `text` as a whole token: not inside a longer run of letters and digits
// ("cam1" is in "cam1_json", not in "cam10_json").
bool ContainsToken(std::string_view text, std::string_view name) {
  for (size_t at = text.find(name); at != std::string_view::npos; at = text.find(name, at + 1)) {
    const size_t end = at + name.size();
    if ((at == 0 || !IsAlphanumeric(text[at - 1])) &&
        (end == text.size() || !IsAlphanumeric(text[end])))
      return true;
  }
  return false;
}

// "cam2" before "cam10": digit runs compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i_end = i, j_end = j;
      while (i_end < a.size() && std::isdigit(static_cast<unsigned char>(a[i_end]))) ++i_end;
      while (j_end < b.size() && std::isdigit(static_cast<unsigned char>(b[j_end]))) ++j_end;
      const std::string_view da = std::string_view(a).substr(i, i_end - i),
                             db = std::string_view(b).substr(j, j_end - j);
      const std::string_view ta = da.substr(std::min(da.find_first_not_of('0'), da.size())),
                             tb = db.substr(std::min(db.find_first_not_of('0'), db.size()));
      if (ta.size() != tb.size()) return ta.size() < tb.size();
      if (ta != tb) return ta < tb;
      i = i_end;
      j = j_end;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

}  // namespace

std::string CameraEntries::Describe(const std::vector<Camera>& cameras) const {
  std::string text;
  for (size_t v = 0; v < entries.size() && v < cameras.size(); ++v)
    text += (v ? ", " : "") + cameras[v].name + " <- " + entries[v].filename().string();
  return text;
}

CameraEntries MatchCameraEntries(const fs::path& folder, const std::vector<Camera>& cameras,
                                 const std::string& layout) {
  if (!fs::is_directory(folder))
    ThrowInputError(folder.string(), "keypoints", "is not a folder", folder.string());
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.' || name.ends_with(".config.json") ||
        name == "d3p-config.json")
      continue;
    if (fnmatch(layout.c_str(), name.c_str(), 0) == 0) entries.push_back(e.path());
  }
  std::sort(entries.begin(), entries.end(), [](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.filename().string(), b.filename().string());
  });
  // By name: the entry whose name without extensions is the camera's, else the one entry
  // holding the camera's name as a whole token.
  CameraEntries matched;
  for (const Camera& c : cameras) {
    std::vector<fs::path> exact, token;
    for (const fs::path& e : entries) {
      const std::string file = e.filename().string();
      if (c.name.empty()) continue;
      if (file.substr(0, file.find('.')) == c.name) exact.push_back(e);
      if (ContainsToken(file, c.name)) token.push_back(e);
    }
    const std::vector<fs::path>& hits = exact.size() == 1 ? exact : token;
    if (hits.size() != 1) break;
    matched.entries.push_back(hits[0]);
  }
  std::vector<fs::path> distinct = matched.entries;
  std::sort(distinct.begin(), distinct.end());
  if (matched.entries.size() == cameras.size() &&
      std::adjacent_find(distinct.begin(), distinct.end()) == distinct.end()) {
    matched.match = CameraMatch::kByName;
    return matched;
  }
  if (entries.size() != cameras.size()) {
    ThrowInputError(folder.string(), "--layout",
                    std::to_string(entries.size()) + " entries match, for " +
                        std::to_string(cameras.size()) +
                        " cameras (and the cameras' names do not pick one entry each)",
                    layout);
  }
  matched.entries = entries;
  matched.match = CameraMatch::kBySortedOrder;
  return matched;
}

std::string KeypointFolderReport::Describe() const {
  std::string text = "keypoint layout " + layout;
  if (empty_people > 0)
    text += "; " + std::to_string(empty_people) + " empty person entries skipped";
  if (undetected_people > 0)
    text += "; " + std::to_string(undetected_people) + " people with no keypoint detected skipped";
  return text;
}

std::vector<FrameDetections> ReadKeypointFolder(const fs::path& folder,
                                                const std::vector<Camera>& cameras,
                                                const KeypointFolderOptions& options,
                                                CameraEntries* matched_out,
                                                KeypointFolderReport* report_out) {
  CameraEntries matched = MatchCameraEntries(folder, cameras, options.layout);
  if (matched_out) *matched_out = matched;
  const std::vector<fs::path>& entries = matched.entries;
  KeypointFolderReport report;
  std::vector<std::map<int64_t, RawDetections>> raw(entries.size());
  for (size_t v = 0; v < entries.size(); ++v)
    raw[v] = ReadCameraEntry(entries[v], options, &report);
  // 25 keypoints that no option or file names: BODY_25 or BODY_25B, told
  // apart by the geometry of every such person in the take.
  LayoutVotes votes;
  bool undecided = false;
  std::set<std::string> layouts;
  for (const auto& camera : raw) {
    for (const auto& [frame, detections] : camera) {
      if (detections.people.empty()) continue;
      if (detections.layout_decided) {
        layouts.insert(std::string(KeypointLayoutName(detections.layout)));
        continue;
      }
      undecided = true;
      for (const PersonKeypoints& p : detections.people) votes.Add(p);
    }
  }
  std::optional<KeypointLayout> recognised;
  if (undecided) {
    std::string why;
    recognised = votes.Decide(&why);
    if (!recognised)
      ThrowInputError(folder.string(), "keypoint layout",
                      "25 keypoints per person could be BODY_25 or BODY_25B and their geometry "
                      "does not tell (" +
                          why + "); name it with --keypoint-layout body25 or body25b",
                      "25 keypoints");
    layouts.insert(std::string(KeypointLayoutName(*recognised)) + " (recognised: " + why + ")");
  }
  for (const std::string& l : layouts) report.layout += (report.layout.empty() ? "" : ", ") + l;
  if (report.layout.empty()) report.layout = "none (no person detected)";
  if (options.keypoint_layout) report.layout += " (as given)";
  std::map<int64_t, FrameDetections> frames;
  for (size_t v = 0; v < entries.size(); ++v) {
    for (const auto& [frame, detections] : raw[v]) {
      FrameDetections& f = frames[frame];
      f.frame = frame;
      f.views.resize(cameras.size());
      const KeypointLayout layout = detections.layout_decided ? detections.layout : *recognised;
      for (const PersonKeypoints& p : detections.people)
        f.views[v].push_back(ToD3pKeypoints(p, layout));
    }
  }
  if (report_out) *report_out = report;
  std::vector<FrameDetections> out;
  for (auto& [frame, f] : frames) out.push_back(std::move(f));
  return out;
}

namespace {

constexpr std::pair<unsigned char, const char*> kSwapGroupNames[] = {
    {kSwapArms, "arms"}, {kSwapLegs, "legs"}, {kSwapFace, "face"}};

json NumberOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

std::string SerializeJoints3dJsonl(const std::vector<FrameJoints>& frames,
                                   const std::vector<std::string>& camera_names) {
  std::string out;
  for (const FrameJoints& f : frames) {
    json line;
    line["frame"] = f.frame;
    json joints = json::array();
    for (int k = 0; k < kNumKeypoints; ++k) {
      const JointEstimate& j = f.joints[k];
      json o;
      o["name"] = KeypointNames()[k];
      o["status"] = JointStatusName(j.status);
      if (j.valid()) {
        o["position"] = {j.point.x(), j.point.y(), j.point.z()};
        const Eigen::Matrix3d& c = j.covariance;
        o["covariance"] = {c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)};
      } else {
        o["position"] = nullptr;
      }
      json views = json::array();
      for (size_t v = 0; v < camera_names.size(); ++v) {
        if (j.views_used >> v & 1) views.push_back(camera_names[v]);
      }
      o["views"] = views;
      json errors = json::array();
      for (size_t v = 0; v < camera_names.size(); ++v)
        errors.push_back(
            NumberOrNull(v < j.reprojection_error_px.size() ? j.reprojection_error_px[v] : NAN));
      o["reprojection_error_px"] = errors;
      if (!j.valid() && j.geometry != TriangulationStatus::kOk)
        o["geometry"] = TriangulationStatusName(j.geometry);
      joints.push_back(o);
    }
    line["joints"] = joints;
    line["people"] = f.person;
    json swaps = json::object();
    for (size_t v = 0; v < f.swapped.size() && v < camera_names.size(); ++v) {
      if (!f.swapped[v]) continue;
      json groups = json::array();
      for (const auto& [bit, name] : kSwapGroupNames) {
        if (f.swapped[v] & bit) groups.push_back(name);
      }
      swaps[camera_names[v]] = groups;
    }
    line["swaps_repaired"] = swaps;
    out += line.dump() + "\n";
  }
  return out;
}

std::vector<FrameJoints> ParseJoints3dJsonl(std::string_view text, std::string_view source,
                                            const std::vector<std::string>& camera_names) {
  std::vector<FrameJoints> frames;
  size_t line_number = 0, begin = 0;
  const size_t num_views = camera_names.size();
  auto view_index = [&](const std::string& name, const JsonField& where) {
    const auto it = std::find(camera_names.begin(), camera_names.end(), name);
    if (it == camera_names.end()) {
      const json value = name;
      where.Fail("names no camera of the calibration", &value);
    }
    return static_cast<int>(it - camera_names.begin());
  };
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    const std::string where_line = std::string(source) + ":" + std::to_string(line_number);
    const JsonField root(where_line);
    const json doc = ParseJsonText(line, where_line);
    RequireObject(doc, root);
    FrameJoints f;
    f.frame = ReadInteger(RequireMember(doc, "frame", root), root["frame"]);
    if (!frames.empty() && f.frame <= frames.back().frame)
      root["frame"].Fail("is not after the previous line's frame", &doc["frame"]);
    const json& joints = RequireArray(RequireMember(doc, "joints", root), root["joints"]);
    if (joints.size() != kNumKeypoints) root["joints"].Fail("must hold 18 joints");
    for (int k = 0; k < kNumKeypoints; ++k) {
      const JsonField at = root["joints"][static_cast<size_t>(k)];
      const json& o = RequireObject(joints[k], at);
      const std::string name = ReadString(RequireMember(o, "name", at), at["name"]);
      if (name != KeypointNames()[k])
        at["name"].Fail("is not the joint expected here (" + std::string(KeypointNames()[k]) + ")",
                        &o["name"]);
      JointEstimate& j = f.joints[k];
      const std::string status = ReadString(RequireMember(o, "status", at), at["status"]);
      const std::optional<JointStatus> parsed = ParseJointStatus(status);
      if (!parsed)
        at["status"].Fail("is not all_views, subset, previous_frame, interpolated or missing",
                          &o["status"]);
      j.status = *parsed;
      const json& position = RequireMember(o, "position", at);
      if (j.valid()) {
        const std::vector<double> p = ReadDoubleArray(position, at["position"], 3);
        j.point = {p[0], p[1], p[2]};
        const std::vector<double> c =
            ReadDoubleArray(RequireMember(o, "covariance", at), at["covariance"], 6);
        j.covariance << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
      } else if (!position.is_null()) {
        at["position"].Fail("must be null for a missing joint", &position);
      }
      const json& views = RequireArray(RequireMember(o, "views", at), at["views"]);
      for (size_t i = 0; i < views.size(); ++i) {
        j.views_used |= ViewMask{1}
                        << view_index(ReadString(views[i], at["views"][i]), at["views"][i]);
      }
      const json& errors =
          RequireArray(RequireMember(o, "reprojection_error_px", at), at["reprojection_error_px"]);
      if (errors.size() != num_views)
        at["reprojection_error_px"].Fail("must hold one value per camera (" +
                                         std::to_string(num_views) + ")");
      j.reprojection_error_px.assign(num_views, std::numeric_limits<double>::quiet_NaN());
      for (size_t v = 0; v < num_views; ++v) {
        if (errors[v].is_null()) continue;
        j.reprojection_error_px[v] = ReadFiniteDouble(errors[v], at["reprojection_error_px"][v]);
        j.views_detected |= ViewMask{1} << v;
      }
    }
    const json& people = RequireArray(RequireMember(doc, "people", root), root["people"]);
    if (people.size() != num_views)
      root["people"].Fail("must hold one value per camera (" + std::to_string(num_views) + ")");
    for (size_t v = 0; v < num_views; ++v)
      f.person.push_back(static_cast<int>(ReadInteger(people[v], root["people"][v])));
    f.swapped.assign(num_views, 0);
    if (const json* swaps = FindMember(doc, "swaps_repaired", root)) {
      for (const auto& [camera, groups] : RequireObject(*swaps, root["swaps_repaired"]).items()) {
        const JsonField at = root["swaps_repaired"][camera];
        const int v = view_index(camera, at);
        for (size_t i = 0; i < RequireArray(groups, at).size(); ++i) {
          const std::string g = ReadString(groups[i], at[i]);
          bool known = false;
          for (const auto& [bit, name] : kSwapGroupNames) {
            if (g == name) {
              f.swapped[v] |= bit;
              known = true;
            }
          }
          if (!known) at[i].Fail("is not arms, legs or face", &groups[i]);
        }
      }
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

void WriteJoints3dJsonl(const fs::path& path, const std::vector<FrameJoints>& frames,
                        const std::vector<std::string>& camera_names) {
  WriteFileAtomic(path, SerializeJoints3dJsonl(frames, camera_names));
}

std::vector<FrameJoints> ReadJoints3dJsonl(const fs::path& path,
                                           const std::vector<std::string>& camera_names) {
  return ParseJoints3dJsonl(ReadTextFile(path), path.string(), camera_names);
}

std::string SerializeTrc(const std::vector<FrameJoints>& frames, double frame_rate,
                         const std::string& file_name) {
  D3P_REQUIRE(frame_rate > 0) << "frame rate " << frame_rate;
  std::ostringstream o;
  o.precision(9);
  const size_t n = frames.size();
  const int64_t first = n ? frames.front().frame : 0;
  o << "PathFileType\t4\t(X/Y/Z)\t" << file_name << "\n";
  o << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigN"
       "umFrames\n";
  o << frame_rate << "\t" << frame_rate << "\t" << n << "\t" << kNumKeypoints << "\tm\t"
    << frame_rate << "\t" << first + 1 << "\t" << n << "\n";
  o << "Frame#\tTime";
  for (int k = 0; k < kNumKeypoints; ++k) o << "\t" << KeypointNames()[k] << "\t\t";
  o << "\n\t";
  for (int k = 1; k <= kNumKeypoints; ++k) o << "\tX" << k << "\tY" << k << "\tZ" << k;
  o << "\n\n";
  for (const FrameJoints& f : frames) {
    // OpenSim counts frames from 1: frame id 0 is Frame# 1, at time 0.
    o << f.frame + 1 << "\t" << static_cast<double>(f.frame) / frame_rate;
    for (const JointEstimate& j : f.joints) {
      if (j.valid()) {
        o << "\t" << j.point.y() << "\t" << j.point.z() << "\t" << j.point.x();
      } else {
        o << "\t\t\t";
      }
    }
    o << "\n";
  }
  return o.str();
}

std::string SerializeJointsCsv(const std::vector<FrameJoints>& frames, double frame_rate) {
  D3P_REQUIRE(frame_rate > 0) << "frame rate " << frame_rate;
  std::ostringstream o;
  o.precision(9);
  o << "frame,time_s";
  for (int k = 0; k < kNumKeypoints; ++k) {
    const std::string n(KeypointNames()[k]);
    o << "," << n << "_x," << n << "_y," << n << "_z," << n << "_status," << n << "_views";
  }
  o << "\n";
  for (const FrameJoints& f : frames) {
    o << f.frame << "," << static_cast<double>(f.frame) / frame_rate;
    for (const JointEstimate& j : f.joints) {
      if (j.valid()) {
        o << "," << j.point.x() << "," << j.point.y() << "," << j.point.z();
      } else {
        o << ",,,";
      }
      o << "," << JointStatusName(j.status) << "," << std::popcount(j.views_used);
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace d3p
