// Pose2Sim calibration TOML: one [cam_xx] table per camera with name, size
// [w, h], matrix (3x3), distortions (k1 k2 p1 p2 [k3 [k4 k5 k6]]), rotation
// (Rodrigues, world to camera), translation (m) and fisheye; plus [metadata].

#include <toml++/toml.h>

#include <sstream>

#include "core/camera_formats.h"
#include "core/error.h"

namespace d3p {
namespace {

class TableReader {
 public:
  TableReader(const toml::table& table, std::string source, std::string section)
      : table_(table), source_(std::move(source)), section_(std::move(section)) {}

  std::string Field(const std::string& key) const { return section_ + "." + key; }

  const toml::node& Require(const std::string& key) const {
    const toml::node* node = table_.get(key);
    if (!node) ThrowInputError(source_, Field(key), "missing required field");
    return *node;
  }

  double Number(const toml::node& node, const std::string& field) const {
    if (const auto* v = node.as_floating_point()) {
      if (!std::isfinite(v->get()))
        ThrowInputError(source_, field, "must be finite", FormatDouble(v->get()));
      return v->get();
    }
    if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
    ThrowInputError(source_, field, "expected a number", Describe(node));
  }

  std::vector<double> Numbers(const toml::node& node, const std::string& field,
                              std::optional<size_t> size) const {
    const toml::array* array = node.as_array();
    if (!array) ThrowInputError(source_, field, "expected an array of numbers", Describe(node));
    if (size && array->size() != *size) {
      ThrowInputError(source_, field, "expected " + std::to_string(*size) + " numbers",
                      std::to_string(array->size()) + " numbers");
    }
    std::vector<double> out;
    for (size_t i = 0; i < array->size(); ++i) {
      out.push_back(Number(*array->get(i), field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  std::vector<double> Numbers(const std::string& key, std::optional<size_t> size) const {
    return Numbers(Require(key), Field(key), size);
  }

  Eigen::Matrix3d Matrix(const std::string& key) const {
    const toml::array* rows = Require(key).as_array();
    if (!rows || rows->size() != 3) {
      ThrowInputError(source_, Field(key), "expected a 3x3 matrix as three rows of three numbers",
                      Describe(Require(key)));
    }
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) {
      const auto row = Numbers(*rows->get(r), Field(key) + "[" + std::to_string(r) + "]", 3);
      for (int c = 0; c < 3; ++c) m(r, c) = row[c];
    }
    return m;
  }

  std::string Describe(const toml::node& node) const {
    std::ostringstream s;
    node.visit([&](const auto& value) { s << value; });
    std::string text = s.str();
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    return text;
  }

  const std::string& source() const { return source_; }

 private:
  const toml::table& table_;
  std::string source_;
  std::string section_;
};

std::string TomlString(const std::string& value) {
  std::ostringstream s;
  s << toml::value<std::string>(value);
  return s.str();
}

std::string NumberList(const double* values, int count) {
  std::string s = "[ ";
  for (int i = 0; i < count; ++i) s += (i ? ", " : "") + FormatDouble(values[i]);
  return s + "]";
}

}  // namespace

std::vector<Camera> ParsePose2SimToml(std::string_view text, std::string_view source) {
  const std::string src(source);
  toml::table doc;
  try {
    doc = toml::parse(text, src);
  } catch (const toml::parse_error& e) {
    ThrowInputError(src, "",
                    "invalid TOML at line " + std::to_string(e.source().begin.line) + ", column " +
                        std::to_string(e.source().begin.column) + ": " +
                        std::string(e.description()));
  }
  std::vector<Camera> cameras;
  for (const auto& [key, node] : doc) {
    const std::string section(key.str());
    if (section == "metadata") continue;
    const toml::table* table = node.as_table();
    if (!table) ThrowInputError(src, section, "expected a [" + section + "] camera table");
    const TableReader r(*table, src, section);
    Camera c;
    if (const toml::node* name = table->get("name")) {
      if (!name->is_string())
        ThrowInputError(src, r.Field("name"), "expected a string", r.Describe(*name));
      c.name = name->as_string()->get();
    } else {
      c.name = section;
    }
    const auto size = r.Numbers("size", 2);
    c.width = CheckedImageSize(size[0], src, r.Field("size[0]"));
    c.height = CheckedImageSize(size[1], src, r.Field("size[1]"));
    SetFromCameraMatrix(r.Matrix("matrix"), src, r.Field("matrix"), &c);
    SetDistortionChecked(r.Numbers("distortions", std::nullopt), src, r.Field("distortions"), &c,
                         /*zeros_mean_pinhole=*/true);
    const auto rotation = r.Numbers("rotation", 3);
    const auto translation = r.Numbers("translation", 3);
    c.cam_from_world =
        Rigid3d::FromAngleAxis(Eigen::Vector3d(rotation[0], rotation[1], rotation[2]),
                               Eigen::Vector3d(translation[0], translation[1], translation[2]));
    if (const toml::node* fisheye = table->get("fisheye")) {
      if (!fisheye->is_boolean())
        ThrowInputError(src, r.Field("fisheye"), "expected true or false", r.Describe(*fisheye));
      if (fisheye->as_boolean()->get()) {
        ThrowInputError(src, r.Field("fisheye"), "fisheye cameras are not supported", "true");
      }
    }
    CheckCameraOrThrow(c, src);
    cameras.push_back(std::move(c));
  }
  return cameras;
}

std::string SerializePose2SimToml(const std::vector<Camera>& cameras) {
  std::ostringstream s;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = cameras[i];
    // Numbered section names keep the file's camera order through TOML's key sorting.
    char section[32];
    std::snprintf(section, sizeof(section), "cam_%02zu", i + 1);
    const double size[2] = {static_cast<double>(c.width), static_cast<double>(c.height)};
    const double row0[3] = {c.fx, 0.0, c.cx}, row1[3] = {0.0, c.fy, c.cy},
                 row2[3] = {0.0, 0.0, 1.0};
    const Eigen::VectorXd d = c.DistortionVector();
    const double zeros[4] = {0, 0, 0, 0};
    const Eigen::Vector3d r = c.cam_from_world.AngleAxis();
    const Eigen::Vector3d& t = c.cam_from_world.translation;
    s << "[" << section << "]\n";
    s << "name = " << TomlString(c.name) << "\n";
    s << "size = " << NumberList(size, 2) << "\n";
    s << "matrix = [ " << NumberList(row0, 3) << ", " << NumberList(row1, 3) << ", "
      << NumberList(row2, 3) << "]\n";
    s << "distortions = " << (d.size() ? NumberList(d.data(), d.size()) : NumberList(zeros, 4))
      << "\n";
    s << "rotation = " << NumberList(r.data(), 3) << "\n";
    s << "translation = " << NumberList(t.data(), 3) << "\n";
    s << "fisheye = false\n\n";
  }
  s << "[metadata]\nadjusted = false\nerror = 0.0\n";
  return s.str();
}

}  // namespace d3p
