#include "body/bvh.h"

#include <charconv>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {
namespace {

constexpr int kMaxJoints = 1024;
constexpr int64_t kMaxValues = int64_t{1} << 28;  // 2 GiB of doubles

class Tokenizer {
 public:
  Tokenizer(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  std::string_view Next() {
    SkipSpace();
    if (pos_ >= text_.size()) Fail("unexpected end of file");
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  void Expect(std::string_view word) {
    const std::string_view got = Next();
    if (got != word) Fail("expected '" + std::string(word) + "'", got);
  }
  double Number() {
    const std::string_view token = Next();
    double value = 0;
    const char* begin = token.data() + (token[0] == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, token.data() + token.size(), value);
    if (r.ec != std::errc() || r.ptr != token.data() + token.size() || !std::isfinite(value)) {
      Fail("expected a finite number", token);
    }
    // Offsets and translations in cm or m, angles in degrees: a million is no motion capture.
    constexpr double kLargestValue = 1e6;
    if (std::abs(value) > kLargestValue) Fail("a value beyond +-1e6 (no real clip has one)", token);
    return value;
  }
  int64_t Integer() {
    const std::string_view token = Next();
    int64_t value = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
    if (r.ec != std::errc() || r.ptr != token.data() + token.size())
      Fail("expected an integer", token);
    return value;
  }
  // The rest of the current line (joint names may contain spaces).
  std::string RestOfLine() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::string s(text_.substr(start, pos_ - start));
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
  }
  [[noreturn]] void Fail(const std::string& what, std::string_view got = {}) const {
    ThrowInputError(source_, "line " + std::to_string(Line()), what,
                    got.empty() ? std::string() : std::string(got.substr(0, 40)));
  }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  size_t Line() const {
    size_t line = 1;
    for (size_t i = 0; i < pos_ && i < text_.size(); ++i) line += text_[i] == '\n';
    return line;
  }

  std::string_view text_;
  std::string_view source_;
  size_t pos_ = 0;
};

BvhChannel ParseChannel(Tokenizer& t) {
  const std::string_view name = t.Next();
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [text, channel] : kNames) {
    if (name == text) return channel;
  }
  t.Fail("unknown channel; expected X/Y/Z position or rotation", name);
}

// Parses "{ OFFSET .. [CHANNELS ..] (JOINT ..|End Site ..)* }" for joint `index`.
void ParseJointBody(Tokenizer& t, int index, BvhMotion* motion) {
  t.Expect("{");
  t.Expect("OFFSET");
  Eigen::Vector3d offset;
  for (int i = 0; i < 3; ++i) offset[i] = t.Number();
  motion->joints[index].offset = offset;
  std::string_view word = t.Next();
  if (word == "CHANNELS" && !motion->joints[index].end_site) {
    const int64_t count = t.Integer();
    if (count < 0 || count > 6) t.Fail("a joint has 0 to 6 channels", std::to_string(count));
    motion->joints[index].first_channel = motion->num_channels;
    for (int64_t i = 0; i < count; ++i) motion->joints[index].channels.push_back(ParseChannel(t));
    motion->num_channels += static_cast<int>(count);
    word = t.Next();
  }
  while (word != "}") {
    if (motion->joints[index].end_site) t.Fail("an End Site has no children", word);
    BvhJoint child;
    child.parent = index;
    if (word == "JOINT") {
      child.name = t.RestOfLine();
      if (child.name.empty()) t.Fail("JOINT needs a name");
    } else if (word == "End") {
      t.Expect("Site");
      child.name = motion->joints[index].name + "_end";
      child.end_site = true;
    } else {
      t.Fail("expected JOINT, End Site or '}'", word);
    }
    if (motion->joints.size() >= kMaxJoints) t.Fail("more than 1024 joints");
    motion->joints.push_back(std::move(child));
    ParseJointBody(t, static_cast<int>(motion->joints.size()) - 1, motion);
    word = t.Next();
  }
}

Eigen::Matrix3d AxisRotation(BvhChannel channel, double degrees) {
  const double radians = degrees * std::numbers::pi / 180.0;
  switch (channel) {
    case BvhChannel::kXrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case BvhChannel::kYrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitY()).toRotationMatrix();
    case BvhChannel::kZrotation:
      return Eigen::AngleAxisd(radians, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    default:
      return Eigen::Matrix3d::Identity();
  }
}

}  // namespace

int BvhMotion::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Isometry3d BvhMotion::LocalTransform(int joint, int frame) const {
  const BvhJoint& j = joints[joint];
  Eigen::Vector3d translation = j.offset;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  for (size_t c = 0; c < j.channels.size(); ++c) {
    const double v = values(frame, j.first_channel + static_cast<int>(c));
    switch (j.channels[c]) {
      case BvhChannel::kXposition:
        translation.x() += v;
        break;
      case BvhChannel::kYposition:
        translation.y() += v;
        break;
      case BvhChannel::kZposition:
        translation.z() += v;
        break;
      default:
        rotation = rotation * AxisRotation(j.channels[c], v);
        break;
    }
  }
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
  local.linear() = rotation;
  local.translation() = translation;
  return local;
}

void BvhMotion::ForwardKinematics(int frame, std::vector<Eigen::Isometry3d>* out) const {
  out->resize(joints.size());
  for (size_t i = 0; i < joints.size(); ++i) {
    const Eigen::Isometry3d local = LocalTransform(static_cast<int>(i), frame);
    (*out)[i] = joints[i].parent < 0 ? local : (*out)[joints[i].parent] * local;
  }
}

BvhMotion ParseBvh(std::string_view text, std::string_view source) {
  Tokenizer t(text, source);
  BvhMotion motion;
  t.Expect("HIERARCHY");
  t.Expect("ROOT");
  BvhJoint root;
  root.name = t.RestOfLine();
  if (root.name.empty()) t.Fail("ROOT needs a name");
  motion.joints.push_back(std::move(root));
  ParseJointBody(t, 0, &motion);
  t.Expect("MOTION");
  t.Expect("Frames:");
  const int64_t frames = t.Integer();
  if (frames < 0 || frames > kMaxValues / std::max(1, motion.num_channels)) {
    t.Fail("frame count out of range", std::to_string(frames));
  }
  t.Expect("Frame");
  t.Expect("Time:");
  motion.frame_time = t.Number();
  constexpr double kShortestFrameTime = 1e-4, kLongestFrameTime = 10;  // 10 kHz .. 0.1 Hz
  if (!(motion.frame_time >= kShortestFrameTime && motion.frame_time <= kLongestFrameTime))
    t.Fail("Frame Time must lie in [0.0001, 10] seconds", FormatDouble(motion.frame_time));
  motion.values.resize(frames, motion.num_channels);
  for (int64_t f = 0; f < frames; ++f) {
    for (int c = 0; c < motion.num_channels; ++c) motion.values(f, c) = t.Number();
  }
  if (!t.AtEnd()) t.Fail("more values than Frames × channels", t.Next());
  return motion;
}

BvhMotion ReadBvh(const std::filesystem::path& path) {
  return ParseBvh(ReadTextFile(path), path.string());
}

}  // namespace d3p
