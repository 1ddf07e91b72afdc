// COLMAP text model: cameras.txt (CAMERA_ID MODEL WIDTH HEIGHT PARAMS...) and
// images.txt (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then a line of
// 2D points). Each image becomes one d3p camera named after the image.
// COLMAP's principal point is 0.5 px larger than d3p's (pixel-centre convention).

#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/text_lines.h"

namespace d3p {
namespace {

constexpr double kColmapPixelOffset = 0.5;

struct Line {
  size_t number = 0;
  std::string text;
};

std::vector<std::string> SplitWords(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

class LineReader {
 public:
  LineReader(std::string_view text, std::string source)
      : text_(StripUtf8Bom(text)), source_(std::move(source)) {}
  // Next line that is neither empty nor a comment.
  bool NextDataLine(Line* line) {
    while (NextLine(line)) {
      const size_t first = line->text.find_first_not_of(" \t\r");
      if (first == std::string::npos || line->text[first] == '#') continue;
      return true;
    }
    return false;
  }
  bool NextLine(Line* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line->text = std::string(text_.substr(pos_, end - pos_));
    line->number = ++number_;
    pos_ = end + 1;
    return true;
  }
  const std::string& source() const { return source_; }

 private:
  std::string_view text_;
  std::string source_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

std::string Where(const LineReader& reader, const Line& line) {
  return reader.source() + ":" + std::to_string(line.number);
}

double ParseNumber(const std::string& word, const LineReader& reader, const Line& line,
                   const std::string& field) {
  double value = 0;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), value);
  if (r.ec != std::errc() || r.ptr != word.data() + word.size() || !std::isfinite(value)) {
    ThrowInputError(Where(reader, line), field, "expected a finite number", word.substr(0, 40));
  }
  return value;
}

int64_t ParseId(const std::string& word, const LineReader& reader, const Line& line,
                const std::string& field) {
  int64_t value = 0;
  const auto r = std::from_chars(word.data(), word.data() + word.size(), value);
  if (r.ec != std::errc() || r.ptr != word.data() + word.size()) {
    ThrowInputError(Where(reader, line), field, "expected an integer id", word.substr(0, 40));
  }
  return value;
}

struct ModelSpec {
  const char* name;
  int num_params;
  bool single_focal;
  int num_distortion;  // leading k1 k2 p1 p2 k3.. in d3p order
};

// Distortion parameter order of each model maps onto d3p's k1 k2 p1 p2 k3 k4 k5 k6.
constexpr ModelSpec kModels[] = {
    {"SIMPLE_PINHOLE", 3, true, 0}, {"PINHOLE", 4, false, 0}, {"SIMPLE_RADIAL", 4, true, 1},
    {"RADIAL", 5, true, 2},         {"OPENCV", 8, false, 4},  {"FULL_OPENCV", 12, false, 8},
};

const ModelSpec* FindModel(const std::string& name) {
  for (const ModelSpec& m : kModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

// The smallest COLMAP model that holds the camera exactly.
const ModelSpec& ChooseModel(const Camera& c) {
  int last_nonzero = -1;  // highest d3p distortion index that is non-zero
  for (int i = 0; i < kMaxDistortionParams; ++i) {
    if (c.distortion[i] != 0.0) last_nonzero = i;
  }
  const bool single_focal = c.fx == c.fy;
  if (last_nonzero < 0) return single_focal ? kModels[0] : kModels[1];
  if (single_focal && last_nonzero == 0) return kModels[2];
  if (single_focal && last_nonzero == 1) return kModels[3];
  if (last_nonzero <= 3) return kModels[4];
  return kModels[5];
}

}  // namespace

ColmapTextModel SerializeColmapText(const std::vector<Camera>& cameras) {
  std::ostringstream cams, images;
  cams << "# Camera list with one line of data per camera:\n"
       << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
       << "# Number of cameras: " << cameras.size() << "\n";
  images << "# Image list with two lines of data per image:\n"
         << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
         << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
         << "# Number of images: " << cameras.size() << ", mean observations per image: 0\n";
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    const ModelSpec& m = ChooseModel(c);
    const int id = static_cast<int>(i) + 1;
    cams << id << " " << m.name << " " << c.width << " " << c.height;
    if (m.single_focal) {
      cams << " " << FormatDouble(c.fx);
    } else {
      cams << " " << FormatDouble(c.fx) << " " << FormatDouble(c.fy);
    }
    cams << " " << FormatDouble(c.cx + kColmapPixelOffset) << " "
         << FormatDouble(c.cy + kColmapPixelOffset);
    for (int k = 0; k < m.num_distortion; ++k) cams << " " << FormatDouble(c.distortion[k]);
    cams << "\n";
    const Eigen::Quaterniond& q = c.cam_from_world.rotation;
    const Eigen::Vector3d& t = c.cam_from_world.translation;
    images << id << " " << FormatDouble(q.w()) << " " << FormatDouble(q.x()) << " "
           << FormatDouble(q.y()) << " " << FormatDouble(q.z()) << " " << FormatDouble(t.x()) << " "
           << FormatDouble(t.y()) << " " << FormatDouble(t.z()) << " " << id << " " << c.name
           << "\n\n";
  }
  ColmapTextModel model;
  model.cameras_txt = cams.str();
  model.images_txt = images.str();
  model.points3d_txt =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: 0, mean track length: 0\n";
  return model;
}

std::vector<Camera> ParseColmapText(std::string_view cameras_txt, std::string_view images_txt,
                                    std::string_view source) {
  std::map<int64_t, Camera> intrinsics;
  LineReader cam_reader(cameras_txt, std::string(source) + "/cameras.txt");
  Line line;
  while (cam_reader.NextDataLine(&line)) {
    const auto w = SplitWords(line.text);
    if (w.size() < 4) {
      ThrowInputError(Where(cam_reader, line), "",
                      "expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS...", line.text.substr(0, 60));
    }
    const int64_t id = ParseId(w[0], cam_reader, line, "CAMERA_ID");
    const ModelSpec* m = FindModel(w[1]);
    if (!m) {
      ThrowInputError(Where(cam_reader, line), "MODEL",
                      "unsupported camera model; d3p reads SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, "
                      "RADIAL, OPENCV and FULL_OPENCV",
                      w[1].substr(0, 40));
    }
    if (static_cast<int>(w.size()) != 4 + m->num_params) {
      ThrowInputError(
          Where(cam_reader, line), "PARAMS",
          std::string(m->name) + " takes " + std::to_string(m->num_params) + " parameters",
          std::to_string(w.size() - 4) + " given");
    }
    Camera c;
    c.width = CheckedImageSize(ParseNumber(w[2], cam_reader, line, "WIDTH"),
                               Where(cam_reader, line), "WIDTH");
    c.height = CheckedImageSize(ParseNumber(w[3], cam_reader, line, "HEIGHT"),
                                Where(cam_reader, line), "HEIGHT");
    std::vector<double> p;
    for (size_t k = 4; k < w.size(); ++k) {
      p.push_back(ParseNumber(w[k], cam_reader, line, "PARAMS[" + std::to_string(k - 4) + "]"));
    }
    size_t next = 0;
    c.fx = p[next++];
    c.fy = m->single_focal ? c.fx : p[next++];
    c.cx = p[next++] - kColmapPixelOffset;
    c.cy = p[next++] - kColmapPixelOffset;
    std::vector<double> distortion(p.begin() + next, p.end());
    if (!distortion.empty() && distortion.size() < 4) distortion.resize(4, 0.0);
    // COLMAP has no 5-coefficient model; the writer stores opencv5 as
    // FULL_OPENCV with k4 = k5 = k6 = 0, so read that back as opencv5.
    if (distortion.size() == 8 && distortion[5] == 0 && distortion[6] == 0 && distortion[7] == 0) {
      distortion.resize(5);
    }
    SetDistortionChecked(distortion, Where(cam_reader, line), "PARAMS", &c);
    std::string why;
    if (!c.Check(&why)) ThrowInputError(Where(cam_reader, line), "", why);
    if (!intrinsics.emplace(id, c).second) {
      ThrowInputError(Where(cam_reader, line), "CAMERA_ID", "duplicate camera id", w[0]);
    }
  }

  std::vector<Camera> cameras;
  std::set<std::string> names;
  LineReader image_reader(images_txt, std::string(source) + "/images.txt");
  while (image_reader.NextDataLine(&line)) {
    const auto w = SplitWords(line.text);
    if (w.size() < 10) {
      ThrowInputError(Where(image_reader, line), "",
                      "expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME",
                      line.text.substr(0, 60));
    }
    static constexpr const char* kFields[] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = ParseNumber(w[1 + k], image_reader, line, kFields[k]);
    const int64_t camera_id = ParseId(w[8], image_reader, line, "CAMERA_ID");
    const auto it = intrinsics.find(camera_id);
    if (it == intrinsics.end()) {
      ThrowInputError(Where(image_reader, line), "CAMERA_ID", "no such camera in cameras.txt",
                      w[8]);
    }
    Camera c = it->second;
    // Image names may contain spaces: the name is the rest of the line.
    std::istringstream in(line.text);
    std::string skip;
    for (int k = 0; k < 9; ++k) in >> skip;
    std::getline(in >> std::ws, c.name);
    while (!c.name.empty() && (c.name.back() == '\r' || c.name.back() == ' ')) c.name.pop_back();
    if (!names.insert(c.name).second) {
      ThrowInputError(Where(image_reader, line), "NAME", "duplicate image name", c.name);
    }
    const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      ThrowInputError(Where(image_reader, line), "QW QX QY QZ", "quaternion must have unit norm",
                      FormatDouble(q.norm()));
    }
    c.cam_from_world.rotation = q.normalized();
    c.cam_from_world.translation = Eigen::Vector3d(v[4], v[5], v[6]);
    cameras.push_back(std::move(c));
    image_reader.NextLine(&line);  // the POINTS2D line, possibly empty
  }
  return cameras;
}

}  // namespace d3p
