#include "body/body_model_file.h"

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"

namespace d3p {

// File format: "D3PBODY\n", uint32 version, uint32 0, uint64 header length,
// the JSON header (padded with spaces to 8 bytes), then the arrays it lists.

namespace {

constexpr char kMagic[8] = {'D', '3', 'P', 'B', 'O', 'D', 'Y', '\n'};
constexpr std::uint32_t kVersion = 1;
constexpr size_t kPreamble = 24;

std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

template <typename T>
void AppendPod(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

struct ArrayWriter {
  std::string blob;
  nlohmann::json sections = nlohmann::json::array();

  template <typename T>
  void Add(const std::string& name, const char* dtype, std::vector<size_t> shape,
           const std::vector<T>& values) {
    while (blob.size() % 8 != 0) blob.push_back('\0');
    sections.push_back({{"name", name},
                        {"dtype", dtype},
                        {"shape", shape},
                        {"offset", blob.size()},
                        {"bytes", values.size() * sizeof(T)}});
    blob.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
};

nlohmann::json ParametersJson(const auto& params) {
  nlohmann::json a = nlohmann::json::array();
  for (const ShapeParameter& p : params) {
    a.push_back({{"name", p.name}, {"description", p.description}, {"sigma", p.sigma}});
    if (p.HasSexValues()) {
      a.back()["female"] = p.female;
      a.back()["male"] = p.male;
    }
  }
  return a;
}

}  // namespace

std::string SerializeBodyModel(const BodyModel& model) {
  std::string why;
  if (!model.Check(&why)) throw Error("body model '" + model.name + "' is not valid: " + why);
  const int n = model.num_vertices(), f = model.num_triangles();
  ArrayWriter w;
  std::vector<double> d;
  for (const auto& v : model.mesh.rest_vertices) d.insert(d.end(), {v.x(), v.y(), v.z()});
  w.Add("rest_vertices", "f64", {size_t(n), 3}, d);
  d.clear();
  for (const auto& v : model.rest.joint_positions) d.insert(d.end(), {v.x(), v.y(), v.z()});
  w.Add("rest_joints", "f64", {model.rest.joint_positions.size(), 3}, d);
  std::vector<std::int32_t> ints;
  d.clear();
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      ints.push_back(model.mesh.influence_joints[i][k]);
      d.push_back(model.mesh.influence_weights[i][k]);
    }
  }
  w.Add("influence_joints", "i32", {size_t(n), size_t(kMaxInfluences)}, ints);
  w.Add("influence_weights", "f64", {size_t(n), size_t(kMaxInfluences)}, d);
  ints.clear();
  for (const auto& t : model.triangles) ints.insert(ints.end(), t.begin(), t.end());
  w.Add("triangles", "i32", {size_t(f), 3}, ints);
  std::vector<float> uv;
  for (const auto& c : model.corner_uvs) {
    for (const auto& p : c) uv.insert(uv.end(), {p.x(), p.y()});
  }
  w.Add("corner_uvs", "f32", {size_t(f), 3, 2}, uv);
  w.Add("triangle_charts", "u8", {size_t(f)}, model.triangle_charts);
  const ShapeBasis& b = model.mesh.shape_basis;
  if (!b.empty()) {
    std::vector<std::int32_t> starts(b.vertex_start.begin(), b.vertex_start.end());
    std::vector<std::int32_t> comps(b.component.begin(), b.component.end());
    d.clear();
    for (const auto& o : b.offset) d.insert(d.end(), {o.x(), o.y(), o.z()});
    w.Add("shape_basis_vertex_start", "i32", {starts.size()}, starts);
    w.Add("shape_basis_component", "i32", {comps.size()}, comps);
    w.Add("shape_basis_offset", "f64", {b.offset.size(), 3}, d);
  }
  nlohmann::json header;
  header["format"] = "d3p body model";
  header["name"] = model.name;
  header["provenance"] = model.provenance;
  nlohmann::json joints = nlohmann::json::array();
  for (const JointSpec& j : Skeleton::Default().joints()) joints.push_back(j.name);
  header["skeleton_joints"] = joints;
  header["alpha"] = ParametersJson(model.alpha);
  header["beta"] = ParametersJson(model.beta);
  nlohmann::json landmarks = nlohmann::json::array();
  for (const Landmark& l : model.landmarks)
    landmarks.push_back({{"name", l.name}, {"vertex", l.vertex}});
  header["landmarks"] = landmarks;
  if (!model.measurement_offsets_mm.empty())
    header["measurement_offsets_mm"] = model.measurement_offsets_mm;
  if (!model.measurement_offset_slopes_mm.empty())
    header["measurement_offset_slopes_mm"] = model.measurement_offset_slopes_mm;
  nlohmann::json keypoints = nlohmann::json::array();
  for (int k = 0; k < kNumKeypoints; ++k) {
    nlohmann::json kp = {{"name", KeypointNames()[k]},
                         {"joints", nlohmann::json::array()},
                         {"vertices", nlohmann::json::array()}};
    for (const auto& [j, wt] : model.keypoints[k].joints)
      kp["joints"].push_back({Skeleton::Default().joint(j).name, wt});
    for (const auto& [v, wt] : model.keypoints[k].vertices) kp["vertices"].push_back({v, wt});
    keypoints.push_back(kp);
  }
  header["keypoints"] = keypoints;
  header["sections"] = w.sections;
  header["data_bytes"] = w.blob.size();
  char hash[17];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(Fnv1a64(w.blob)));
  header["data_fnv1a64"] = hash;
  std::string header_text = header.dump(1);
  header_text.push_back('\n');
  while (header_text.size() % 8 != 0) header_text.push_back(' ');
  std::string out(kMagic, sizeof(kMagic));
  AppendPod(&out, kVersion);
  AppendPod(&out, std::uint32_t{0});
  AppendPod(&out, static_cast<std::uint64_t>(header_text.size()));
  out += header_text;
  out += w.blob;
  return out;
}

void WriteBodyModel(const BodyModel& model, const std::filesystem::path& path) {
  WriteFileAtomic(path, SerializeBodyModel(model));
}

namespace {

// The member `key` of `j`, or null where `j` is not an object or lacks it
// (const operator[] on a missing key is undefined behaviour in nlohmann::json).
const nlohmann::json& Member(const nlohmann::json& j, const char* key) {
  static const nlohmann::json null;
  if (!j.is_object()) return null;
  const auto it = j.find(key);
  return it == j.end() ? null : *it;
}

class SectionReader {
 public:
  SectionReader(std::string_view source, const nlohmann::json& sections, std::string_view blob)
      : source_(source), blob_(blob) {
    if (!sections.is_array()) ThrowInputError(source_, "sections", "not an array");
    for (const auto& s : sections) sections_.push_back(s);
  }

  bool Has(const std::string& name) const { return Find(name) != nullptr; }

  // The section's values; checks dtype, element count against `shape` (−1 = any) and bounds.
  template <typename T>
  std::vector<T> Get(const std::string& name, const char* dtype,
                     std::vector<long long> shape) const {
    const nlohmann::json* s = Find(name);
    if (!s) ThrowInputError(source_, "sections", "missing section", name);
    const std::string field = "sections." + name;
    if (!Member(*s, "dtype").is_string() || Member(*s, "dtype").get<std::string>() != dtype) {
      ThrowInputError(source_, field + ".dtype", std::string("expected ") + dtype,
                      Member(*s, "dtype").dump());
    }
    const nlohmann::json& got_shape = Member(*s, "shape");
    if (!got_shape.is_array() || got_shape.size() != shape.size())
      ThrowInputError(source_, field + ".shape", "wrong rank", got_shape.dump());
    size_t count = 1;
    for (size_t k = 0; k < shape.size(); ++k) {
      if (!got_shape[k].is_number_unsigned())
        ThrowInputError(source_, field + ".shape", "not a size", got_shape.dump());
      const auto dim = got_shape[k].get<std::uint64_t>();
      if (shape[k] >= 0 && dim != static_cast<std::uint64_t>(shape[k])) {
        ThrowInputError(source_, field + ".shape",
                        "dimension " + std::to_string(k) + " should be " + std::to_string(shape[k]),
                        got_shape.dump());
      }
      if (dim > (1ull << 31))
        ThrowInputError(source_, field + ".shape", "too large", got_shape.dump());
      count *= dim;
    }
    if (!Member(*s, "offset").is_number_unsigned() || !Member(*s, "bytes").is_number_unsigned()) {
      ThrowInputError(source_, field, "offset and bytes must be sizes");
    }
    const auto offset = Member(*s, "offset").get<std::uint64_t>(),
               bytes = Member(*s, "bytes").get<std::uint64_t>();
    if (bytes != count * sizeof(T))
      ThrowInputError(source_, field + ".bytes", "does not match the shape", std::to_string(bytes));
    if (offset > blob_.size() || bytes > blob_.size() - offset) {
      ThrowInputError(source_, field, "extends past the end of the file (truncated?)",
                      std::to_string(offset) + "+" + std::to_string(bytes));
    }
    std::vector<T> values(count);
    if (bytes) std::memcpy(values.data(), blob_.data() + offset, bytes);
    return values;
  }
  long long Dim(const std::string& name, int k) const {
    const nlohmann::json* s = Find(name);
    if (!s || !Member(*s, "shape").is_array() ||
        Member(*s, "shape").size() <= static_cast<size_t>(k) ||
        !Member(*s, "shape")[k].is_number_unsigned()) {
      ThrowInputError(source_, "sections." + name + ".shape", "missing or malformed");
    }
    return static_cast<long long>(Member(*s, "shape")[k].get<std::uint64_t>());
  }

 private:
  const nlohmann::json* Find(const std::string& name) const {
    for (const auto& s : sections_) {
      if (Member(s, "name") == name) return &s;
    }
    return nullptr;
  }
  std::string_view source_;
  std::string_view blob_;
  std::vector<nlohmann::json> sections_;
};

template <typename T>
T Field(const nlohmann::json& j, const std::string& key, std::string_view source,
        const std::string& path) {
  if (!j.is_object() || !j.contains(key)) ThrowInputError(source, path + key, "missing");
  try {
    return j[key].get<T>();
  } catch (const nlohmann::json::exception&) {
    ThrowInputError(source, path + key, "wrong type", j[key].dump());
  }
}

template <size_t N>
void ReadParameters(const nlohmann::json& header, const std::string& key, std::string_view source,
                    std::array<ShapeParameter, N>* out) {
  const auto& a = header.contains(key) ? header[key] : nlohmann::json();
  if (!a.is_array() || a.size() != N)
    ThrowInputError(source, key, "expected an array of " + std::to_string(N),
                    a.dump().substr(0, 80));
  for (size_t i = 0; i < N; ++i) {
    const std::string path = key + "[" + std::to_string(i) + "].";
    (*out)[i].name = Field<std::string>(a[i], "name", source, path);
    (*out)[i].description = Field<std::string>(a[i], "description", source, path);
    (*out)[i].sigma = Field<double>(a[i], "sigma", source, path);
    if (a[i].contains("female") || a[i].contains("male")) {
      (*out)[i].female = Field<double>(a[i], "female", source, path);
      (*out)[i].male = Field<double>(a[i], "male", source, path);
      if (!(*out)[i].HasSexValues() || !std::isfinite((*out)[i].female) ||
          !std::isfinite((*out)[i].male))
        ThrowInputError(source, path + "male",
                        "the female and male values must differ and be finite",
                        std::to_string((*out)[i].male));
    }
  }
}

}  // namespace

BodyModel ParseBodyModel(std::string_view bytes, std::string_view source) {
  if (bytes.size() < kPreamble || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    ThrowInputError(source, "magic",
                    "not a d3p body model (expected a file starting with D3PBODY)");
  }
  std::uint32_t version;
  std::uint64_t header_bytes;
  std::memcpy(&version, bytes.data() + 8, 4);
  std::memcpy(&header_bytes, bytes.data() + 16, 8);
  if (version != kVersion)
    ThrowInputError(source, "version", "unsupported (this d3p reads version 1)",
                    std::to_string(version));
  if (header_bytes > bytes.size() - kPreamble) {
    ThrowInputError(source, "header", "longer than the file (truncated?)",
                    std::to_string(header_bytes));
  }
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.substr(kPreamble, header_bytes));
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError(source, "header", std::string("malformed JSON: ") + e.what());
  }
  if (!header.is_object()) ThrowInputError(source, "header", "not a JSON object");
  const std::string_view blob = bytes.substr(kPreamble + header_bytes);
  const auto data_bytes = Field<std::uint64_t>(header, "data_bytes", source, "");
  if (blob.size() != data_bytes) {
    ThrowInputError(
        source, "data_bytes",
        "the file holds " + std::to_string(blob.size()) + " data bytes (truncated or padded?)",
        std::to_string(data_bytes));
  }
  char hash[17];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(Fnv1a64(blob)));
  const auto want_hash = Field<std::string>(header, "data_fnv1a64", source, "");
  if (want_hash != hash)
    ThrowInputError(source, "data_fnv1a64",
                    std::string("checksum mismatch, the data hashes to ") + hash, want_hash);

  const Skeleton& skeleton = Skeleton::Default();
  const auto joint_names = Field<std::vector<std::string>>(header, "skeleton_joints", source, "");
  if (static_cast<int>(joint_names.size()) != skeleton.num_joints()) {
    ThrowInputError(source, "skeleton_joints",
                    "expected " + std::to_string(skeleton.num_joints()) + " joints",
                    std::to_string(joint_names.size()));
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (joint_names[j] != skeleton.joint(j).name) {
      ThrowInputError(source, "skeleton_joints[" + std::to_string(j) + "]",
                      "expected " + skeleton.joint(j).name, joint_names[j]);
    }
  }
  BodyModel model;
  model.name = Field<std::string>(header, "name", source, "");
  model.provenance = Field<std::string>(header, "provenance", source, "");
  ReadParameters(header, "alpha", source, &model.alpha);
  ReadParameters(header, "beta", source, &model.beta);

  const SectionReader r(source, header.contains("sections") ? header["sections"] : nlohmann::json(),
                        blob);
  const long long n = r.Dim("rest_vertices", 0), f = r.Dim("triangles", 0);
  const auto verts = r.Get<double>("rest_vertices", "f64", {n, 3});
  for (long long i = 0; i < n; ++i)
    model.mesh.rest_vertices.emplace_back(verts[3 * i], verts[3 * i + 1], verts[3 * i + 2]);
  const auto joints = r.Get<double>("rest_joints", "f64", {skeleton.num_joints(), 3});
  for (int j = 0; j < skeleton.num_joints(); ++j)
    model.rest.joint_positions.emplace_back(joints[3 * j], joints[3 * j + 1], joints[3 * j + 2]);
  const auto inf_j = r.Get<std::int32_t>("influence_joints", "i32", {n, kMaxInfluences});
  const auto inf_w = r.Get<double>("influence_weights", "f64", {n, kMaxInfluences});
  model.mesh.influence_joints.resize(n);
  model.mesh.influence_weights.resize(n);
  for (long long i = 0; i < n; ++i) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      model.mesh.influence_joints[i][k] = inf_j[i * kMaxInfluences + k];
      model.mesh.influence_weights[i][k] = inf_w[i * kMaxInfluences + k];
    }
  }
  const auto tris = r.Get<std::int32_t>("triangles", "i32", {f, 3});
  const auto uvs = r.Get<float>("corner_uvs", "f32", {f, 3, 2});
  model.triangle_charts = r.Get<std::uint8_t>("triangle_charts", "u8", {f});
  model.triangles.resize(f);
  model.corner_uvs.resize(f);
  for (long long t = 0; t < f; ++t) {
    for (int k = 0; k < 3; ++k) {
      model.triangles[t][k] = tris[3 * t + k];
      model.corner_uvs[t][k] = Eigen::Vector2f(uvs[6 * t + 2 * k], uvs[6 * t + 2 * k + 1]);
    }
  }
  if (r.Has("shape_basis_vertex_start")) {
    ShapeBasis& b = model.mesh.shape_basis;
    const long long e = r.Dim("shape_basis_component", 0);
    b.vertex_start = r.Get<std::int32_t>("shape_basis_vertex_start", "i32", {n + 1});
    b.component = r.Get<std::int32_t>("shape_basis_component", "i32", {e});
    const auto offsets = r.Get<double>("shape_basis_offset", "f64", {e, 3});
    for (long long k = 0; k < e; ++k)
      b.offset.emplace_back(offsets[3 * k], offsets[3 * k + 1], offsets[3 * k + 2]);
  }
  const auto& landmarks = header.contains("landmarks") ? header["landmarks"] : nlohmann::json();
  if (!landmarks.is_array()) ThrowInputError(source, "landmarks", "missing or not an array");
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const std::string path = "landmarks[" + std::to_string(i) + "].";
    model.landmarks.push_back({Field<std::string>(landmarks[i], "name", source, path),
                               Field<int>(landmarks[i], "vertex", source, path)});
  }
  auto offset_mm = [&](const nlohmann::json& value, const std::string& field) {
    if (!value.is_number()) ThrowInputError(source, field, "expected a number (mm)", value.dump());
    const double mm = value.get<double>();
    if (!IsValidMeasurementOffset(mm))
      ThrowInputError(
          source, field,
          "expected at most " + FormatDouble(kMaxMeasurementOffsetMm) + " mm either way",
          value.dump());
    return mm;
  };
  auto object_at = [&](const nlohmann::json& value, const std::string& field,
                       const char* expected) -> const nlohmann::json& {
    if (!value.is_object()) ThrowInputError(source, field, expected, value.dump());
    return value;
  };
  if (header.contains("measurement_offsets_mm")) {
    const auto& offsets = object_at(header["measurement_offsets_mm"], "measurement_offsets_mm",
                                    "expected an object of name: mm");
    for (const auto& [name, value] : offsets.items())
      model.measurement_offsets_mm[name] = offset_mm(value, "measurement_offsets_mm." + name);
  }
  if (header.contains("measurement_offset_slopes_mm")) {
    const auto& slopes =
        object_at(header["measurement_offset_slopes_mm"], "measurement_offset_slopes_mm",
                  "expected an object of name: {beta: mm per unit}");
    for (const auto& [name, per_beta] : slopes.items()) {
      const std::string field = "measurement_offset_slopes_mm." + name;
      for (const auto& [beta_name, value] :
           object_at(per_beta, field, "expected an object of beta: mm per unit").items()) {
        if (model.FindBeta(beta_name) < 0)
          ThrowInputError(source, field + "." + beta_name, "not one of the model's beta names",
                          beta_name);
        model.measurement_offset_slopes_mm[name][beta_name] =
            offset_mm(value, field + "." + beta_name);
      }
    }
  }
  const auto& keypoints = header.contains("keypoints") ? header["keypoints"] : nlohmann::json();
  if (!keypoints.is_array() || keypoints.size() != kNumKeypoints)
    ThrowInputError(source, "keypoints", "expected an array of 18");
  for (int k = 0; k < kNumKeypoints; ++k) {
    const std::string path = "keypoints[" + std::to_string(k) + "].";
    if (Field<std::string>(keypoints[k], "name", source, path) != KeypointNames()[k]) {
      ThrowInputError(source, path + "name", "expected " + std::string(KeypointNames()[k]),
                      keypoints[k]["name"].dump());
    }
    for (const auto& [name, w] :
         Field<std::vector<std::pair<std::string, double>>>(keypoints[k], "joints", source, path)) {
      const int j = skeleton.FindJoint(name);
      if (j < 0) ThrowInputError(source, path + "joints", "unknown joint", name);
      model.keypoints[k].joints.emplace_back(j, w);
    }
    model.keypoints[k].vertices =
        Field<std::vector<std::pair<int, double>>>(keypoints[k], "vertices", source, path);
  }
  std::string why;
  if (!model.Check(&why)) ThrowInputError(source, "", "inconsistent model: " + why);
  return model;
}

BodyModel ReadBodyModel(const std::filesystem::path& path) {
  return ParseBodyModel(ReadTextFile(path), path.string());
}

}  // namespace d3p
