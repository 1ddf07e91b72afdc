#include "body/body_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body/chart_flattening.h"
#include "body/mesh_topology.h"
#include "body/surface_quality.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/json_fields.h"

namespace d3p {
namespace {

template <int N>
Eigen::Matrix<double, N, 1> NumberArray(const nlohmann::json& j, const std::string& source,
                                        const std::string& field) {
  if (!j.is_array() || j.size() != N) {
    const std::string found = j.is_array() ? "an array of " + std::to_string(j.size())
                                           : std::string("a ") + j.type_name();
    ThrowInputError(source, field,
                    "expected an array of " + std::to_string(N) + " numbers, found " + found,
                    j.dump().substr(0, 60));
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    if (!j[i].is_number() || !std::isfinite(j[i].get<double>())) {
      ThrowInputError(source, field + "[" + std::to_string(i) + "]", "not a finite number",
                      j[i].dump());
    }
    v[i] = j[i].get<double>();
  }
  return v;
}

nlohmann::json ParseFile(const std::filesystem::path& path) {
  try {
    return nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError(path.string(), "", std::string("malformed JSON: ") + e.what());
  }
}

}  // namespace

void ReadShapeFile(const std::filesystem::path& path, BodyParameters* p) {
  const nlohmann::json j = ParseFile(path);
  if (!j.is_object()) ThrowInputError(path.string(), "", "expected an object with alpha and beta");
  p->alpha = j.contains("alpha") ? NumberArray<kNumBoneScales>(j["alpha"], path.string(), "alpha")
                                 : BoneScaleVector::Zero();
  p->beta = j.contains("beta") ? NumberArray<kNumShapeOffsets>(j["beta"], path.string(), "beta")
                               : ShapeOffsetVector::Zero();
}

void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& p) {
  WriteShapeFile(path, p, nlohmann::json());
}

void WriteShapeFile(const std::filesystem::path& path, const BodyParameters& p,
                    const nlohmann::json& report) {
  nlohmann::json j;
  j["alpha"] = std::vector<double>(p.alpha.data(), p.alpha.data() + kNumBoneScales);
  j["beta"] = std::vector<double>(p.beta.data(), p.beta.data() + kNumShapeOffsets);
  if (!report.is_null()) j["report"] = report;
  WriteFileAtomic(path, j.dump(1) + "\n");
}

void CheckShapeInBox(const BodyModel& model, const BodyParameters& p, std::string_view source,
                     double max_sigmas) {
  auto check = [&](const char* table, int k, double value, const ShapeParameter& parameter) {
    if (std::abs(value) <= max_sigmas * parameter.sigma) return;
    ThrowInputError(source,
                    std::string(table) + "[" + std::to_string(k) + "] (" + parameter.name + ")",
                    "outside the model's box of +-" + FormatDouble(max_sigmas) + " sigma = +-" +
                        FormatDouble(max_sigmas * parameter.sigma) +
                        (max_sigmas < kExtremeShapeBoxSigmas
                             ? " (--allow-extreme widens it to +-" +
                                   FormatDouble(kExtremeShapeBoxSigmas) + " sigma)"
                             : std::string()),
                    FormatDouble(value));
  };
  for (int k = 0; k < kNumBoneScales; ++k) check("alpha", k, p.alpha[k], model.alpha[k]);
  for (int k = 0; k < kNumShapeOffsets; ++k) check("beta", k, p.beta[k], model.beta[k]);
}

void CheckPoseRange(const PoseVector& pose, std::string_view source, std::string_view field) {
  const std::string prefix = field.empty() ? std::string("pose") : std::string(field);
  for (int i = 0; i < kNumPoseDofs; ++i) {
    const bool translation = i < 3, root_rotation = i >= 3 && i < 6;
    const double limit = translation     ? kCourtHalfSizeM
                         : root_rotation ? kLargestRootTurnRad
                                         : kLargestAngleRad;
    if (std::abs(pose[i]) <= limit) continue;
    ThrowInputError(source,
                    prefix + "[" + std::to_string(i) + "] (" + Skeleton::Default().DofName(i) + ")",
                    translation ? "the root must stay within +-" + FormatDouble(limit) +
                                      " m of the origin (the court d3p assumes)"
                                : "an angle must lie within +-" + FormatDouble(limit) + " rad",
                    FormatDouble(pose[i]));
  }
}

PoseVector ReadPoseFile(const std::filesystem::path& path) {
  const nlohmann::json j = ParseFile(path);
  PoseVector pose;
  if (j.is_array()) {
    pose = NumberArray<kNumPoseDofs>(j, path.string(), "");
  } else if (!j.is_object() || !j.contains("pose")) {
    ThrowInputError(path.string(), "pose", "missing (expected {\"pose\": [45 numbers]})");
  } else {
    pose = NumberArray<kNumPoseDofs>(j["pose"], path.string(), "pose");
  }
  CheckPoseRange(pose, path.string(), "pose");
  return pose;
}

std::vector<PoseFrame> ReadPosesJsonl(const std::filesystem::path& path) {
  const std::string text = ReadTextFile(path);
  std::vector<PoseFrame> frames;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  std::map<std::string, int> line_of_frame;
  while (std::getline(lines, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path.string() + ":" + std::to_string(number);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      ThrowInputError(where, "", std::string("malformed JSON: ") + e.what());
    }
    PoseFrame f;
    char id[16];
    std::snprintf(id, sizeof(id), "%06d", static_cast<int>(frames.size()));
    f.frame = id;
    if (j.is_array()) {
      f.pose = NumberArray<kNumPoseDofs>(j, where, "pose");
    } else if (j.is_object() && j.contains("pose")) {
      f.pose = NumberArray<kNumPoseDofs>(j["pose"], where, "pose");
      if (j.contains("frame")) {
        if (j["frame"].is_string())
          f.frame = j["frame"].get<std::string>();
        else if (j["frame"].is_number_integer())
          f.frame = std::to_string(j["frame"].get<long long>());
        else
          ThrowInputError(where, "frame", "must be a string or an integer", j["frame"].dump());
        const bool control = std::any_of(f.frame.begin(), f.frame.end(), [](char c) {
          return static_cast<unsigned char>(c) < 0x20;
        });
        if (f.frame.empty() || f.frame == "." || f.frame == ".." || control ||
            f.frame.find_first_of("/\\") != std::string::npos)
          ThrowInputError(where, "frame", "not usable in a file name", f.frame);
      }
    } else {
      ThrowInputError(where, "",
                      "expected [45 numbers] or {\"frame\": ..., \"pose\": [45 numbers]}");
    }
    CheckPoseRange(f.pose, where, "pose");
    const auto [seen, fresh] = line_of_frame.emplace(f.frame, number);
    if (!fresh) {
      ThrowInputError(where, "frame",
                      "already used on line " + std::to_string(seen->second) +
                          " (frame ids name the label files, so each must be unique)",
                      f.frame);
    }
    frames.push_back(f);
  }
  if (frames.empty()) ThrowInputError(path.string(), "", "no poses");
  return frames;
}

std::string SerializePoseFrame(const PoseFrame& f) {
  nlohmann::json j = {{"frame", f.frame},
                      {"pose", std::vector<double>(f.pose.data(), f.pose.data() + kNumPoseDofs)}};
  return j.dump();
}

std::string DescribeBodyModel(const BodyModel& m, bool search_self_intersections) {
  std::ostringstream s;
  char line[512];
  s << "model: " << m.name << "\nprovenance: " << m.provenance << "\n\n";
  const MeshTopologySummary topo = AnalyzeTopology(m.num_vertices(), m.triangles);
  s << "mesh: " << topo.BriefReport() << "\n";
  if (search_self_intersections) {
    const auto hits = FindSelfIntersections(m.mesh.rest_vertices, m.triangles);
    s << "self-intersections at rest: " << hits.size() << (hits.size() >= 100 ? " or more" : "")
      << " triangle pairs\n";
  }
  const SurfaceQuality quality = MeasureSurfaceQuality(m, m.mesh.rest_vertices);
  std::string why;
  s << "surface at rest: " << quality.BriefReport()
    << (quality.Meets(SurfaceAims{}, &why)
            ? "  meets the aims (docs/body_model.md, \"Surface quality\")\n"
            : "  misses the aims: " + why + "\n");
  int max_influences = 0;
  for (const auto& j : m.mesh.influence_joints) {
    int c = 0;
    for (int x : j) c += x >= 0;
    max_influences = std::max(max_influences, c);
  }
  s << "skinning: at most " << max_influences << " joints per vertex; shape basis "
    << m.mesh.shape_basis.offset.size() << " non-zero vertex offsets ("
    << FormatDouble(static_cast<double>(m.mesh.shape_basis.offset.size()) / m.num_vertices())
    << " per vertex)\n\n";
  s << "charts (UV area ratio: a triangle's share of the chart's UV area over its share of the 3D "
       "area)\n";
  s << " #  name                    triangles  pieces  loops  flipped  area ratio p1..p99  in "
       "[1/4, 4]\n";
  for (const ChartUvStats& c :
       MeasureCharts(m.mesh.rest_vertices, m.triangles, m.triangle_charts, m.corner_uvs)) {
    std::snprintf(line, sizeof(line), "%2d  %-22s %10d %7d %6d %8d  %5.2f..%-7.2f %9.1f%%\n",
                  c.chart, std::string(ChartName(c.chart)).c_str(), c.triangles, c.components,
                  c.boundary_loops, c.flipped, c.area_ratio_p01, c.area_ratio_p99,
                  100 * c.within_factor_4);
    s << line;
  }
  s << "\n" << DescribeSkeleton(Skeleton::Default(), false) << "\n";
  s << "alpha (bone-scale groups; alpha = 0.05 lengthens by 5%)\n";
  for (int k = 0; k < kNumBoneScales; ++k) {
    std::snprintf(line, sizeof(line), "%2d  %-16s sigma %.4f  %s\n", k, m.alpha[k].name.c_str(),
                  m.alpha[k].sigma, m.alpha[k].description.c_str());
    s << line;
  }
  s << "\nbeta (vertex-offset directions)\n";
  for (int k = 0; k < kNumShapeOffsets; ++k) {
    std::snprintf(line, sizeof(line), "%2d  %-18s sigma %.3f  %s\n", k, m.beta[k].name.c_str(),
                  m.beta[k].sigma, m.beta[k].description.c_str());
    s << line;
  }
  s << "\nlandmarks (rest position, m)\n";
  for (const Landmark& l : m.landmarks) {
    const Eigen::Vector3d& p = m.mesh.rest_vertices[l.vertex];
    std::snprintf(line, sizeof(line), "  %-24s vertex %6d  (%.3f, %.3f, %.3f)\n", l.name.c_str(),
                  l.vertex, p.x(), p.y(), p.z());
    s << line;
  }
  return s.str();
}

}  // namespace d3p
