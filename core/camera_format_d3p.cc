// d3p's own cameras.json (docs/formats.md).

#include <set>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/json_fields.h"

namespace d3p {

using nlohmann::json;

namespace {
constexpr const char* kFormatTag = "d3p.cameras";
constexpr int kFormatVersion = 1;
}  // namespace

std::string SerializeCamerasJson(const std::vector<Camera>& cameras) {
  json out;
  out["format"] = kFormatTag;
  out["version"] = kFormatVersion;
  out["cameras"] = json::array();
  for (const Camera& c : cameras) {
    json cam;
    cam["name"] = c.name;
    cam["image_size"] = {c.width, c.height};
    cam["model"] = std::string(DistortionModelName(c.model));
    cam["focal"] = {c.fx, c.fy};
    cam["principal_point"] = {c.cx, c.cy};
    std::vector<double> distortion(c.distortion.begin(),
                                   c.distortion.begin() + NumDistortionParams(c.model));
    cam["distortion"] = distortion;
    const Eigen::Quaterniond& q = c.cam_from_world.rotation;
    cam["cam_from_world"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                             {"translation",
                              {c.cam_from_world.translation.x(), c.cam_from_world.translation.y(),
                               c.cam_from_world.translation.z()}}};
    out["cameras"].push_back(cam);
  }
  return out.dump(2) + "\n";
}

std::vector<Camera> ParseCamerasJson(std::string_view text, std::string_view source) {
  const json doc = ParseJsonText(text, source);
  const JsonField root{std::string(source)};
  RequireObject(doc, root);
  const std::string tag = ReadString(RequireMember(doc, "format", root), root["format"]);
  if (tag != kFormatTag)
    root["format"].Fail(std::string("expected \"") + kFormatTag + "\"", &doc["format"]);
  const int64_t version = ReadInteger(RequireMember(doc, "version", root), root["version"]);
  if (version != kFormatVersion) {
    root["version"].Fail("unsupported version (this d3p reads version 1)", &doc["version"]);
  }
  const json& list = RequireArray(RequireMember(doc, "cameras", root), root["cameras"]);
  std::vector<Camera> cameras;
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const JsonField at = root["cameras"][i];
    const json& j = RequireObject(list[i], at);
    Camera c;
    c.name = ReadString(RequireMember(j, "name", at), at["name"]);
    if (c.name.empty()) at["name"].Fail("must not be empty", &j["name"]);
    if (!names.insert(c.name).second) at["name"].Fail("duplicate camera name", &j["name"]);
    const auto size = ReadDoubleArray(RequireMember(j, "image_size", at), at["image_size"], 2);
    c.width = CheckedImageSize(size[0], source, at["image_size"][0].path());
    c.height = CheckedImageSize(size[1], source, at["image_size"][1].path());
    const std::string model_name = ReadString(RequireMember(j, "model", at), at["model"]);
    const auto model = ParseDistortionModel(model_name);
    if (!model)
      at["model"].Fail("unknown model; expected pinhole, opencv4, opencv5 or opencv8", &j["model"]);
    const auto focal = ReadDoubleArray(RequireMember(j, "focal", at), at["focal"], 2);
    const auto pp =
        ReadDoubleArray(RequireMember(j, "principal_point", at), at["principal_point"], 2);
    c.fx = focal[0];
    c.fy = focal[1];
    c.cx = pp[0];
    c.cy = pp[1];
    const auto distortion = ReadDoubleArray(RequireMember(j, "distortion", at), at["distortion"],
                                            static_cast<size_t>(NumDistortionParams(*model)));
    SetDistortionChecked(distortion, source, at["distortion"].path(), &c);
    const JsonField pose_at = at["cam_from_world"];
    const json& pose = RequireObject(RequireMember(j, "cam_from_world", at), pose_at);
    const auto q =
        ReadDoubleArray(RequireMember(pose, "rotation_wxyz", pose_at), pose_at["rotation_wxyz"], 4);
    const auto t =
        ReadDoubleArray(RequireMember(pose, "translation", pose_at), pose_at["translation"], 3);
    const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
    const double norm = rotation.norm();
    if (std::abs(norm - 1.0) > 1e-6) {
      pose_at["rotation_wxyz"].Fail(
          "quaternion must have unit norm (norm " + FormatDouble(norm) + ")",
          &pose["rotation_wxyz"]);
    }
    c.cam_from_world.rotation = rotation.normalized();
    c.cam_from_world.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    std::string why;
    if (!c.Check(&why)) at.Fail(why);
    cameras.push_back(std::move(c));
  }
  return cameras;
}

}  // namespace d3p
