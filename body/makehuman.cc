#include "body/makehuman.h"

#include <charconv>
#include <cmath>
#include <set>

#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"

namespace d3p {
namespace {

class LineCursor {
 public:
  LineCursor(std::string_view text, std::string_view source) : text_(text), source_(source) {}
  bool Next() {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    line_ = text_.substr(pos_, end - pos_);
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    word_ = 0;
    return true;
  }
  // Next whitespace-separated word of the line; empty at its end.
  std::string_view Word() {
    while (word_ < line_.size() && (line_[word_] == ' ' || line_[word_] == '\t')) ++word_;
    const size_t start = word_;
    while (word_ < line_.size() && line_[word_] != ' ' && line_[word_] != '\t') ++word_;
    return line_.substr(start, word_ - start);
  }
  std::string_view Rest() {
    while (word_ < line_.size() && (line_[word_] == ' ' || line_[word_] == '\t')) ++word_;
    return line_.substr(word_);
  }
  double Number() {
    const std::string_view w = Word();
    double v = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size() || !std::isfinite(v)) {
      Fail("expected a finite number", w);
    }
    return v;
  }
  [[noreturn]] void Fail(const std::string& what, std::string_view got = {}) const {
    ThrowInputError(source_, "line " + std::to_string(number_), what,
                    std::string(got.substr(0, 40)));
  }

 private:
  std::string_view text_, source_, line_;
  size_t pos_ = 0, word_ = 0, number_ = 0;
};

int ParseIndex(std::string_view text, int count, const LineCursor& cursor, const char* what) {
  int value = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() || value == 0) {
    cursor.Fail(std::string("bad ") + what + " index", text);
  }
  const int index = value > 0 ? value - 1 : count + value;  // OBJ is 1-based; negatives count back
  if (index < 0 || index >= count) {
    cursor.Fail(std::string(what) + " index out of range (" + std::to_string(count) + " so far)",
                text);
  }
  return index;
}

}  // namespace

int PolygonMesh::FindGroup(std::string_view name) const {
  for (size_t i = 0; i < groups.size(); ++i) {
    if (groups[i] == name) return static_cast<int>(i);
  }
  return -1;
}

PolygonMesh ParseObj(std::string_view text, std::string_view source) {
  PolygonMesh mesh;
  LineCursor c(text, source);
  int group = -1;
  while (c.Next()) {
    const std::string_view kind = c.Word();
    if (kind == "v") {
      const double x = c.Number(), y = c.Number(), z = c.Number();
      mesh.positions.emplace_back(x, y, z);
    } else if (kind == "vt") {
      const double u = c.Number(), v = c.Number();
      mesh.texcoords.emplace_back(u, v);
    } else if (kind == "f") {
      PolygonMesh::Face face;
      face.group = group;
      for (std::string_view corner = c.Word(); !corner.empty(); corner = c.Word()) {
        if (face.num_corners == 4) c.Fail("faces of more than 4 corners are not supported");
        const size_t slash = corner.find('/');
        face.positions[face.num_corners] = ParseIndex(
            corner.substr(0, slash), static_cast<int>(mesh.positions.size()), c, "vertex");
        if (slash != std::string_view::npos) {
          const std::string_view rest = corner.substr(slash + 1);
          const std::string_view vt = rest.substr(0, rest.find('/'));
          if (!vt.empty()) {
            face.texcoords[face.num_corners] =
                ParseIndex(vt, static_cast<int>(mesh.texcoords.size()), c, "texture coordinate");
          }
        }
        ++face.num_corners;
      }
      if (face.num_corners < 3)
        c.Fail("a face needs at least 3 corners", std::to_string(face.num_corners));
      mesh.faces.push_back(face);
    } else if (kind == "g") {
      const std::string name(c.Rest());
      group = mesh.FindGroup(name);
      if (group < 0) {
        group = static_cast<int>(mesh.groups.size());
        mesh.groups.push_back(name);
      }
    } else if (kind.empty() || kind[0] == '#' || kind == "vn" || kind == "s" || kind == "o" ||
               kind == "usemtl" || kind == "mtllib") {
      continue;
    } else {
      c.Fail("unknown OBJ statement", kind);
    }
  }
  return mesh;
}

PolygonMesh ReadObj(const std::filesystem::path& path) {
  return ParseObj(ReadTextFile(path), path.string());
}

std::vector<VertexOffset> ParseMakeHumanTarget(std::string_view text, std::string_view source,
                                               int num_vertices) {
  std::vector<VertexOffset> offsets;
  LineCursor c(text, source);
  while (c.Next()) {
    const std::string_view first = c.Word();
    if (first.empty() || first[0] == '#') continue;
    int index = 0;
    const auto r = std::from_chars(first.data(), first.data() + first.size(), index);
    if (r.ec != std::errc() || r.ptr != first.data() + first.size() || index < 0 ||
        index >= num_vertices) {
      c.Fail("expected a vertex index below " + std::to_string(num_vertices), first);
    }
    VertexOffset o;
    o.vertex = index;
    for (int k = 0; k < 3; ++k) o.offset[k] = c.Number();
    offsets.push_back(o);
  }
  return offsets;
}

int MakeHumanRig::FindBone(std::string_view name) const {
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Vector3d MakeHumanRig::JointPosition(const std::string& joint,
                                            const std::vector<Eigen::Vector3d>& positions) const {
  const auto it = joints.find(joint);
  D3P_REQUIRE(it != joints.end() && !it->second.empty()) << "no joint '" << joint << "'";
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : it->second) sum += positions.at(v);
  return sum / static_cast<double>(it->second.size());
}

MakeHumanRig ParseMakeHumanSkeleton(std::string_view text, std::string_view source,
                                    int num_vertices) {
  const nlohmann::json doc = ParseJsonText(text, source);
  const JsonField root{std::string(source)};
  MakeHumanRig rig;
  const nlohmann::json& joints = RequireObject(RequireMember(doc, "joints", root), root["joints"]);
  for (const auto& [name, list] : joints.items()) {
    const JsonField at = root["joints"][name];
    std::vector<int> vertices;
    for (size_t i = 0; i < RequireArray(list, at).size(); ++i) {
      const int64_t v = ReadInteger(list[i], at[i]);
      if (v < 0 || v >= num_vertices) at[i].Fail("vertex index out of range", &list[i]);
      vertices.push_back(static_cast<int>(v));
    }
    if (vertices.empty()) at.Fail("a joint needs at least one vertex");
    rig.joints[name] = std::move(vertices);
  }
  // Bones are listed by name; order them so that parents come first.
  const nlohmann::json& bones = RequireObject(RequireMember(doc, "bones", root), root["bones"]);
  std::map<std::string, std::string> parent_of;
  for (const auto& [name, bone] : bones.items()) {
    const JsonField at = root["bones"][name];
    MakeHumanRig::Bone b;
    b.name = name;
    b.head = ReadString(RequireMember(bone, "head", at), at["head"]);
    b.tail = ReadString(RequireMember(bone, "tail", at), at["tail"]);
    for (const std::string* joint : {&b.head, &b.tail}) {
      if (!rig.joints.count(*joint)) at.Fail("names an unknown joint '" + *joint + "'");
    }
    const nlohmann::json& parent = RequireMember(bone, "parent", at);
    parent_of[name] = parent.is_null() ? "" : ReadString(parent, at["parent"]);
    rig.bones.push_back(std::move(b));
  }
  std::vector<MakeHumanRig::Bone> ordered;
  std::set<std::string> placed;
  while (ordered.size() < rig.bones.size()) {
    const size_t before = ordered.size();
    for (const MakeHumanRig::Bone& b : rig.bones) {
      const std::string& parent = parent_of[b.name];
      if (placed.count(b.name) || (!parent.empty() && !placed.count(parent))) continue;
      ordered.push_back(b);
      placed.insert(b.name);
    }
    if (ordered.size() == before) root["bones"].Fail("parents form a cycle or name unknown bones");
  }
  rig.bones = std::move(ordered);
  for (MakeHumanRig::Bone& b : rig.bones) {
    const std::string& parent = parent_of[b.name];
    b.parent = parent.empty() ? -1 : rig.FindBone(parent);
  }
  return rig;
}

MakeHumanWeights ParseMakeHumanWeights(std::string_view text, std::string_view source,
                                       int num_vertices) {
  const nlohmann::json doc = ParseJsonText(text, source);
  const JsonField root{std::string(source)};
  const nlohmann::json& weights =
      RequireObject(RequireMember(doc, "weights", root), root["weights"]);
  MakeHumanWeights out;
  for (const auto& [bone, list] : weights.items()) {
    const JsonField at = root["weights"][bone];
    auto& entries = out[bone];
    for (size_t i = 0; i < RequireArray(list, at).size(); ++i) {
      const auto pair = ReadDoubleArray(list[i], at[i], 2);
      if (pair[0] < 0 || pair[0] >= num_vertices || pair[0] != std::floor(pair[0])) {
        at[i][0].Fail("vertex index out of range", &list[i][0]);
      }
      if (pair[1] < 0) at[i][1].Fail("weight must not be negative", &list[i][1]);
      entries.emplace_back(static_cast<int>(pair[0]), pair[1]);
    }
  }
  return out;
}

}  // namespace d3p
