#include "core/keypoints.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/enum_names.h"
#include "core/error.h"
#include "core/json_fields.h"

namespace d3p {

using nlohmann::json;

namespace {

constexpr int kNone = -1;
constexpr double kMaxKeypointCoordinatePx = 1e6;
// Some detectors (RTMPose's SimCC heads) report scores a little above 1; they are read as 1.
// Anything beyond this is no confidence at all.
constexpr double kMaxConfidence = 2;

int ReadPersonId(const json& value, const JsonField& where) {
  const int64_t id = ReadInteger(value, where);
  if (id < -1 || id > std::numeric_limits<int>::max()) where.Fail("must lie in -1..2^31-1", &value);
  return static_cast<int>(id);
}

// For each d3p keypoint, its index in the layout (kNone: derived or absent).
constexpr std::array<int, kNumKeypoints> kFromCoco18 = {0, 1,  2,  3,  4,  5,  6,  7,  8,
                                                        9, 10, 11, 12, 13, 14, 15, 16, 17};
constexpr std::array<int, kNumKeypoints> kFromBody25 = {0,  1,  2,  3,  4,  5,  6,  7,  9,
                                                        10, 11, 12, 13, 14, 15, 16, 17, 18};
// BODY_25B, HALPE_26 and COCO-17 share COCO-17's first 17 keypoints.
constexpr std::array<int, kNumKeypoints> kFromCoco17 = {0,  kNone, 6,  8,  10, 5, 7, 9, 12,
                                                        14, 16,    11, 13, 15, 2, 1, 4, 3};
constexpr int kHalpeNeck = 18;
constexpr int kBody25MidHip = 8;

const std::array<int, kNumKeypoints>& MapFor(KeypointLayout layout) {
  switch (layout) {
    case KeypointLayout::kCoco18:
      return kFromCoco18;
    case KeypointLayout::kBody25:
      return kFromBody25;
    default:
      return kFromCoco17;
  }
}

int NeckIndex(KeypointLayout layout) {
  switch (layout) {
    case KeypointLayout::kCoco18:
    case KeypointLayout::kBody25:
      return 1;
    case KeypointLayout::kHalpe26:
      return kHalpeNeck;
    default:
      return kNone;
  }
}

Keypoint2D Midpoint(const Keypoint2D& a, const Keypoint2D& b) {
  if (a.confidence <= 0 || b.confidence <= 0) return {};
  return {(a.x + b.x) / 2, (a.y + b.y) / 2, std::min(a.confidence, b.confidence)};
}

}  // namespace

const std::array<std::string_view, kNumKeypoints>& KeypointNames() {
  static const std::array<std::string_view, kNumKeypoints> names = {
      "nose",       "neck",       "right_shoulder", "right_elbow", "right_wrist", "left_shoulder",
      "left_elbow", "left_wrist", "right_hip",      "right_knee",  "right_ankle", "left_hip",
      "left_knee",  "left_ankle", "right_eye",      "left_eye",    "right_ear",   "left_ear"};
  return names;
}

namespace {
constexpr EnumNames<KeypointLayout, 5> kKeypointLayoutNames{
    {{{KeypointLayout::kCoco18, "coco18"},
      {KeypointLayout::kBody25, "body25"},
      {KeypointLayout::kBody25B, "body25b"},
      {KeypointLayout::kHalpe26, "halpe26"},
      {KeypointLayout::kCoco17, "coco17"}}}};
}  // namespace

std::string_view KeypointLayoutName(KeypointLayout layout) {
  return kKeypointLayoutNames.Name(layout);
}

std::optional<KeypointLayout> ParseKeypointLayout(std::string_view name) {
  return kKeypointLayoutNames.Parse(name);
}

int NumLayoutKeypoints(KeypointLayout layout) {
  switch (layout) {
    case KeypointLayout::kCoco18:
      return 18;
    case KeypointLayout::kBody25:
    case KeypointLayout::kBody25B:
      return 25;
    case KeypointLayout::kHalpe26:
      return 26;
    case KeypointLayout::kCoco17:
      return 17;
  }
  return 0;
}

std::optional<KeypointLayout> LayoutForCount(int count) {
  switch (count) {
    case 17:
      return KeypointLayout::kCoco17;
    case 18:
      return KeypointLayout::kCoco18;
    case 25:
      return KeypointLayout::kBody25;
    case 26:
      return KeypointLayout::kHalpe26;
    default:
      return std::nullopt;
  }
}

std::array<Keypoint2D, kNumKeypoints> ToD3pKeypoints(const PersonKeypoints& person,
                                                     KeypointLayout layout) {
  D3P_REQUIRE(static_cast<int>(person.keypoints.size()) == NumLayoutKeypoints(layout))
      << "person has " << person.keypoints.size() << " keypoints, layout "
      << KeypointLayoutName(layout) << " has " << NumLayoutKeypoints(layout);
  const auto& map = MapFor(layout);
  std::array<Keypoint2D, kNumKeypoints> out{};
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (map[k] != kNone) out[k] = person.keypoints[map[k]];
  }
  const int neck = NeckIndex(layout);
  out[1] = neck != kNone ? person.keypoints[neck] : Midpoint(out[2], out[5]);
  return out;
}

PersonKeypoints FromD3pKeypoints(const std::array<Keypoint2D, kNumKeypoints>& keypoints,
                                 KeypointLayout layout, int id) {
  PersonKeypoints person;
  person.id = id;
  person.keypoints.assign(NumLayoutKeypoints(layout), Keypoint2D{});
  const auto& map = MapFor(layout);
  for (int k = 0; k < kNumKeypoints; ++k) {
    if (map[k] != kNone) person.keypoints[map[k]] = keypoints[k];
  }
  const int neck = NeckIndex(layout);
  if (neck != kNone) person.keypoints[neck] = keypoints[1];
  if (layout == KeypointLayout::kBody25) {
    person.keypoints[kBody25MidHip] = Midpoint(keypoints[8], keypoints[11]);
  }
  return person;
}

OpenPoseFrame ParseOpenPoseJson(std::string_view text, std::string_view source,
                                std::optional<KeypointLayout> layout) {
  const json doc = ParseJsonText(text, source);
  const JsonField root{std::string(source)};
  const json& people = RequireArray(RequireMember(doc, "people", root), root["people"]);
  OpenPoseFrame frame;
  std::optional<KeypointLayout> found = layout;
  if (!found) {
    if (const json* named = FindMember(doc, "d3p_keypoint_layout", root)) {
      const JsonField at = root["d3p_keypoint_layout"];
      if (!named->is_string()) at.Fail("must be a layout name", named);
      found = ParseKeypointLayout(named->get<std::string>());
      if (!found)
        at.Fail("unknown layout '" + named->get<std::string>() +
                    "' (coco18, body25, body25b, halpe26, coco17)",
                named);
    }
  }
  for (size_t i = 0; i < people.size(); ++i) {
    const JsonField at = root["people"][i];
    const json& p = RequireObject(people[i], at);
    const auto values =
        ReadDoubleArray(RequireMember(p, "pose_keypoints_2d", at), at["pose_keypoints_2d"]);
    if (values.empty()) {
      ++frame.empty_people;
      continue;
    }
    if (values.size() % 3 != 0) {
      at["pose_keypoints_2d"].Fail("length must be a multiple of 3 (x, y, confidence)",
                                   &p["pose_keypoints_2d"]);
    }
    const int count = static_cast<int>(values.size() / 3);
    if (!found) {
      if (count == 25) {
        frame.layout_decided = false;
        found = KeypointLayout::kBody25;
      } else {
        found = LayoutForCount(count);
      }
      if (!found) {
        at["pose_keypoints_2d"].Fail("cannot tell the layout from " + std::to_string(count) +
                                     " keypoints; expected 17, 18, 25 or 26");
      }
    }
    if (count != NumLayoutKeypoints(*found)) {
      at["pose_keypoints_2d"].Fail(
          "expected " + std::to_string(NumLayoutKeypoints(*found)) + " keypoints for layout " +
          std::string(KeypointLayoutName(*found)) + ", found " + std::to_string(count));
    }
    PersonKeypoints person;
    if (const json* id = FindMember(p, "person_id", at)) {
      if (id->is_array() && !id->empty()) {
        person.id = ReadPersonId((*id)[0], at["person_id"][0]);
      } else if (id->is_number()) {
        person.id = ReadPersonId(*id, at["person_id"]);
      }
    }
    bool detected = false;
    for (int k = 0; k < count; ++k) {
      const Keypoint2D kp{values[3 * k], values[3 * k + 1], values[3 * k + 2]};
      if (!(kp.confidence >= 0 && kp.confidence <= kMaxConfidence)) {
        at["pose_keypoints_2d"][3 * k + 2].Fail(
            "confidence must lie in [0, 2] (scores a little above 1 are read as 1)",
            &p["pose_keypoints_2d"][3 * k + 2]);
      }
      for (int axis = 0; axis < 2; ++axis) {
        if (std::abs(values[3 * k + axis]) > kMaxKeypointCoordinatePx) {
          at["pose_keypoints_2d"][3 * k + axis].Fail("a pixel coordinate must lie within +-1e6",
                                                     &p["pose_keypoints_2d"][3 * k + axis]);
        }
      }
      detected = detected || kp.confidence > 0;
      person.keypoints.push_back({kp.x, kp.y, std::min(kp.confidence, 1.0)});
    }
    if (!detected) {
      ++frame.undetected_people;
      continue;
    }
    frame.people.push_back(std::move(person));
  }
  frame.layout = found.value_or(KeypointLayout::kCoco18);
  return frame;
}

void LayoutVotes::Add(const PersonKeypoints& person) {
  if (person.keypoints.size() != 25) return;
  constexpr double kConfident = 0.3;
  const auto& k = person.keypoints;
  auto seen = [&](std::initializer_list<int> ids) {
    for (int i : ids) {
      if (k[size_t(i)].confidence < kConfident) return false;
    }
    return true;
  };
  auto point = [&](int i) { return std::array<double, 2>{k[size_t(i)].x, k[size_t(i)].y}; };
  auto distance = [](std::array<double, 2> a, std::array<double, 2> b) {
    return std::hypot(a[0] - b[0], a[1] - b[1]);
  };
  // BODY_25: keypoint 1 (neck) near the middle of 2 and 5 (the shoulders).
  bool neck_between = false;
  if (seen({1, 2, 5})) {
    const double width = distance(point(2), point(5));
    const std::array<double, 2> middle{(k[2].x + k[5].x) / 2, (k[2].y + k[5].y) / 2};
    neck_between = width > 0 && distance(point(1), middle) < 0.25 * width;
  }
  // BODY_25B: keypoints 1 and 2 (the eyes) near 0 (the nose), against 5 to 6 (the shoulders).
  bool eyes_by_nose = false;
  if (seen({0, 1, 2, 5, 6})) {
    const double width = distance(point(5), point(6));
    eyes_by_nose = width > 0 && distance(point(1), point(0)) < 0.3 * width &&
                   distance(point(2), point(0)) < 0.3 * width;
  }
  if (neck_between && !eyes_by_nose) {
    ++body25;
  } else if (eyes_by_nose && !neck_between) {
    ++body25b;
  } else {
    ++undecided;
  }
}

std::optional<KeypointLayout> LayoutVotes::Decide(std::string* why) const {
  const int decided = body25 + body25b;
  const std::string votes = std::to_string(body25) + " people look like BODY_25 (neck between " +
                            "the shoulders), " + std::to_string(body25b) +
                            " like BODY_25B (eyes beside the nose), " + std::to_string(undecided) +
                            " neither";
  *why = votes;
  if (body25 >= kMinVotes && body25 >= 0.9 * decided) return KeypointLayout::kBody25;
  if (body25b >= kMinVotes && body25b >= 0.9 * decided) return KeypointLayout::kBody25B;
  return std::nullopt;
}

std::string SerializeOpenPoseJson(const OpenPoseFrame& frame) {
  json doc;
  doc["version"] = 1.3;
  doc["d3p_keypoint_layout"] = std::string(KeypointLayoutName(frame.layout));
  doc["people"] = json::array();
  for (const PersonKeypoints& person : frame.people) {
    D3P_REQUIRE(static_cast<int>(person.keypoints.size()) == NumLayoutKeypoints(frame.layout))
        << "person has " << person.keypoints.size() << " keypoints for layout "
        << KeypointLayoutName(frame.layout);
    std::vector<double> values;
    for (const Keypoint2D& kp : person.keypoints) {
      values.insert(values.end(), {kp.x, kp.y, kp.confidence});
    }
    doc["people"].push_back({{"person_id", {person.id}},
                             {"pose_keypoints_2d", values},
                             {"face_keypoints_2d", json::array()},
                             {"hand_left_keypoints_2d", json::array()},
                             {"hand_right_keypoints_2d", json::array()},
                             {"pose_keypoints_3d", json::array()},
                             {"face_keypoints_3d", json::array()},
                             {"hand_left_keypoints_3d", json::array()},
                             {"hand_right_keypoints_3d", json::array()}});
  }
  return doc.dump() + "\n";
}

namespace {

// `results`: a detector's results list, whose third values are keypoint scores; otherwise a
// dataset's annotations, whose third values are COCO visibility flags.
PersonKeypoints ReadCocoAnnotation(const json& a, const JsonField& at, bool results) {
  RequireObject(a, at);
  const auto values = ReadDoubleArray(RequireMember(a, "keypoints", at), at["keypoints"], 17 * 3);
  double score = 1.0;
  if (const json* s = FindMember(a, "score", at)) {
    score = ReadFiniteDouble(*s, at["score"]);
    if (!(score >= 0 && score <= 1)) at["score"].Fail("must lie in [0, 1]", s);
  }
  PersonKeypoints person;
  if (const json* id = FindMember(a, "id", at)) person.id = ReadPersonId(*id, at["id"]);
  for (int k = 0; k < 17; ++k) {
    const double v = values[3 * k + 2];
    if (results ? !(v >= 0 && v <= kMaxConfidence) : (v != 0 && v != 1 && v != 2)) {
      at["keypoints"][3 * k + 2].Fail(
          results ? "a keypoint score must lie in [0, 2]" : "visibility must be 0, 1 or 2 (COCO)",
          &a["keypoints"][3 * k + 2]);
    }
    person.keypoints.push_back({values[3 * k], values[3 * k + 1], v > 0 ? score : 0.0});
  }
  return person;
}

}  // namespace

std::vector<CocoImageKeypoints> ParseCocoKeypointsJson(std::string_view text,
                                                       std::string_view source) {
  const json doc = ParseJsonText(text, source);
  const JsonField root{std::string(source)};
  std::map<int64_t, CocoImageKeypoints> images;
  std::vector<int64_t> order;
  auto image = [&](int64_t id) -> CocoImageKeypoints& {
    auto [it, inserted] = images.try_emplace(id);
    if (inserted) {
      it->second.image_id = id;
      order.push_back(id);
    }
    return it->second;
  };
  const json* annotations = nullptr;
  JsonField annotations_at = root;
  if (doc.is_array()) {
    annotations = &doc;
  } else {
    RequireObject(doc, root);
    if (const json* list = FindMember(doc, "images", root)) {
      RequireArray(*list, root["images"]);
      for (size_t i = 0; i < list->size(); ++i) {
        const JsonField at = root["images"][i];
        const json& im = RequireObject((*list)[i], at);
        CocoImageKeypoints& entry = image(ReadInteger(RequireMember(im, "id", at), at["id"]));
        if (const json* f = FindMember(im, "file_name", at))
          entry.file_name = ReadString(*f, at["file_name"]);
        if (const json* w = FindMember(im, "width", at))
          entry.width = static_cast<int>(ReadInteger(*w, at["width"]));
        if (const json* h = FindMember(im, "height", at))
          entry.height = static_cast<int>(ReadInteger(*h, at["height"]));
      }
    }
    annotations = &RequireMember(doc, "annotations", root);
    annotations_at = root["annotations"];
  }
  RequireArray(*annotations, annotations_at);
  for (size_t i = 0; i < annotations->size(); ++i) {
    const JsonField at = annotations_at[i];
    const json& a = RequireObject((*annotations)[i], at);
    if (const json* category = FindMember(a, "category_id", at)) {
      if (ReadInteger(*category, at["category_id"]) != 1) continue;  // not a person
    }
    if (!a.contains("keypoints")) continue;
    const int64_t id = ReadInteger(RequireMember(a, "image_id", at), at["image_id"]);
    image(id).people.push_back(ReadCocoAnnotation(a, at, doc.is_array()));
  }
  std::vector<CocoImageKeypoints> out;
  for (int64_t id : order) out.push_back(std::move(images[id]));
  return out;
}

std::string SerializeCocoKeypointsJson(const std::vector<CocoImageKeypoints>& images) {
  static constexpr const char* kCoco17Names[] = {
      "nose",           "left_eye",   "right_eye",   "left_ear",   "right_ear",   "left_shoulder",
      "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip",
      "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle"};
  json doc;
  doc["images"] = json::array();
  doc["annotations"] = json::array();
  int64_t annotation_id = 1;
  for (const CocoImageKeypoints& im : images) {
    doc["images"].push_back({{"id", im.image_id},
                             {"file_name", im.file_name},
                             {"width", im.width},
                             {"height", im.height}});
    for (const PersonKeypoints& p : im.people) {
      D3P_REQUIRE(p.keypoints.size() == 17)
          << "COCO people have 17 keypoints, got " << p.keypoints.size();
      std::vector<double> values;
      int visible = 0;
      double score = 0;
      for (const Keypoint2D& kp : p.keypoints) {
        const bool seen = kp.confidence > 0;
        values.insert(values.end(), {kp.x, kp.y, seen ? 2.0 : 0.0});
        visible += seen;
        score = std::max(score, kp.confidence);
      }
      doc["annotations"].push_back({{"id", annotation_id++},
                                    {"image_id", im.image_id},
                                    {"category_id", 1},
                                    {"keypoints", values},
                                    {"num_keypoints", visible},
                                    {"score", score},
                                    {"iscrowd", 0}});
    }
  }
  json names = json::array();
  for (const char* n : kCoco17Names) names.push_back(n);
  doc["categories"] = {
      {{"id", 1}, {"name", "person"}, {"supercategory", "person"}, {"keypoints", names}}};
  return doc.dump(1) + "\n";
}

}  // namespace d3p
