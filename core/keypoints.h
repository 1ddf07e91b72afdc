#pragma once

// 2D keypoints: d3p's 18 keypoints in OpenPose COCO-18 order, and the
// detector layouts they are read from and written to. The order and the
// mapping of each layout to the 18: docs/formats.md, "2D keypoints". Pixel
// coordinates as everywhere in d3p.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace d3p {

inline constexpr int kNumKeypoints = 18;

// d3p's keypoint names in order: nose, neck, right_shoulder, ...
const std::array<std::string_view, kNumKeypoints>& KeypointNames();

enum class KeypointLayout { kCoco18, kBody25, kBody25B, kHalpe26, kCoco17 };

// "coco18", "body25", "body25b", "halpe26", "coco17".
std::string_view KeypointLayoutName(KeypointLayout layout);
std::optional<KeypointLayout> ParseKeypointLayout(std::string_view name);
int NumLayoutKeypoints(KeypointLayout layout);
// The layout with this many keypoints, where unambiguous (25 means BODY_25).
std::optional<KeypointLayout> LayoutForCount(int count);

struct Keypoint2D {
  double x = 0;           // pixels
  double y = 0;           // pixels
  double confidence = 0;  // 0 = not detected
};

// One person's keypoints in some layout.
struct PersonKeypoints {
  int id = -1;  // person id from the file, -1 when unknown
  std::vector<Keypoint2D> keypoints;
};

// Converts to d3p's 18. Neck, where the layout lacks it, is the shoulders'
// midpoint with the lower of their confidences (0 unless both are seen).
std::array<Keypoint2D, kNumKeypoints> ToD3pKeypoints(const PersonKeypoints& person,
                                                     KeypointLayout layout);
// Converts d3p's 18 to a layout; points the 18 cannot give (toes, heels,
// head top) are written undetected, BODY_25's mid-hip from the hips.
PersonKeypoints FromD3pKeypoints(const std::array<Keypoint2D, kNumKeypoints>& keypoints,
                                 KeypointLayout layout, int id = -1);

// OpenPose JSON: {"version":..., "people":[{"person_id":[..], "pose_keypoints_2d":[x,y,c,...]}]}.
// The layout: as given; else as the file names it (d3p writes
// "d3p_keypoint_layout"); else from the keypoint count where it decides (17,
// 18, 26). 25 keypoints may be BODY_25 or BODY_25B: the frame then reads as
// BODY_25 with layout_decided false, for LayoutVotes over many frames to
// decide. Entries with no keypoints (OpenPose's placeholders) and people
// with every confidence 0 are no detections: skipped and counted.
struct OpenPoseFrame {
  KeypointLayout layout = KeypointLayout::kCoco18;
  bool layout_decided = true;
  std::vector<PersonKeypoints> people;
  int empty_people = 0;       // "pose_keypoints_2d": []
  int undetected_people = 0;  // every keypoint at confidence 0
};
OpenPoseFrame ParseOpenPoseJson(std::string_view text, std::string_view source,
                                std::optional<KeypointLayout> layout = std::nullopt);
std::string SerializeOpenPoseJson(const OpenPoseFrame& frame);

// Tells BODY_25 from BODY_25B by where keypoint 1 lies: BODY_25's is the
// neck, between the shoulders (2 and 5); BODY_25B's the left eye, beside the
// nose (0) and the right eye (2), a fraction of the shoulder width (5 to 6)
// away. Each 25-keypoint person with those keypoints confident votes for
// the one layout it fits.
struct LayoutVotes {
  int body25 = 0, body25b = 0;
  int undecided = 0;  // fits both or neither, or lacks the keypoints

  void Add(const PersonKeypoints& person);
  // The layout with at least kMinVotes votes and 90% of the decided ones;
  // else nullopt and *why says what the votes were.
  std::optional<KeypointLayout> Decide(std::string* why) const;
  static constexpr int kMinVotes = 3;
};

// COCO keypoint JSON: a dataset ({"images", "annotations", "categories"}) or a
// results list ([{"image_id", "keypoints", "score"}]). 17 keypoints per person,
// visibility v > 0 read as confidence (the score where given, else 1).
struct CocoImageKeypoints {
  int64_t image_id = 0;
  std::string file_name;  // empty in results lists
  int width = 0, height = 0;
  std::vector<PersonKeypoints> people;  // COCO-17 layout
};
std::vector<CocoImageKeypoints> ParseCocoKeypointsJson(std::string_view text,
                                                       std::string_view source);
// Writes a dataset file with one "person" category.
std::string SerializeCocoKeypointsJson(const std::vector<CocoImageKeypoints>& images);

}  // namespace d3p
