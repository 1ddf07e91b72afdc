#include "core/camera_formats.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numbers>
#include <sstream>

#include "core/enum_names.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/logging.h"
#include "core/text_lines.h"

namespace d3p {
namespace fs = std::filesystem;

namespace {
constexpr EnumNames<CameraFileFormat, 6> kCameraFileFormatNames{
    {{{CameraFileFormat::kD3pJson, "d3p"},
      {CameraFileFormat::kMrcal, "mrcal"},
      {CameraFileFormat::kColmapText, "colmap"},
      {CameraFileFormat::kOpenCvYaml, "opencv-yaml"},
      {CameraFileFormat::kOpenCvXml, "opencv-xml"},
      {CameraFileFormat::kPose2SimToml, "pose2sim"}}}};
}  // namespace

std::string_view CameraFileFormatName(CameraFileFormat format) {
  return kCameraFileFormatNames.Name(format);
}

std::optional<CameraFileFormat> ParseCameraFileFormat(std::string_view name) {
  return kCameraFileFormatNames.Parse(name);
}

size_t MaxCamerasInFormat(CameraFileFormat format) {
  switch (format) {
    case CameraFileFormat::kOpenCvYaml:
    case CameraFileFormat::kOpenCvXml:
      return 2;
    default:
      return static_cast<size_t>(-1);
  }
}

CameraFileFormat GuessCameraFileFormat(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::exists(path / "cameras.txt", ec)) return CameraFileFormat::kColmapText;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (entry.path().extension() == ".cameramodel") return CameraFileFormat::kMrcal;
    }
    ThrowInputError(path.string(), "",
                    "cannot tell the camera format of this folder: it holds neither COLMAP's "
                    "cameras.txt nor .cameramodel files; name it with --from/--to");
  }
  if (ext == ".json") return CameraFileFormat::kD3pJson;
  if (ext == ".cameramodel") return CameraFileFormat::kMrcal;
  if (ext == ".yml" || ext == ".yaml") return CameraFileFormat::kOpenCvYaml;
  if (ext == ".xml") return CameraFileFormat::kOpenCvXml;
  if (ext == ".toml") return CameraFileFormat::kPose2SimToml;
  if (path.filename() == "cameras.txt" || path.filename() == "images.txt") {
    return CameraFileFormat::kColmapText;
  }
  if (ext.empty()) return CameraFileFormat::kColmapText;  // a COLMAP model folder to be written
  ThrowInputError(path.string(), "",
                  "cannot tell the camera format from the extension '" + ext +
                      "'; use .json, .cameramodel, .yml/.yaml, .xml, .toml or a COLMAP folder, "
                      "or name it with --from/--to");
}

namespace {

std::vector<Camera> ReadColmapFolder(const fs::path& path) {
  const fs::path folder =
      fs::is_directory(path) ? path : (path.has_parent_path() ? path.parent_path() : fs::path("."));
  const fs::path cameras = folder / "cameras.txt";
  const fs::path images = folder / "images.txt";
  return ParseColmapText(ReadTextFile(cameras), ReadTextFile(images), folder.string());
}

std::vector<Camera> ReadMrcal(const fs::path& path) {
  std::vector<fs::path> files;
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.path().extension() == ".cameramodel") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) ThrowInputError(path.string(), "", "folder holds no .cameramodel files");
  } else {
    files.push_back(path);
  }
  std::vector<Camera> cameras;
  for (const fs::path& file : files) {
    cameras.push_back(
        ParseMrcalCameraModel(ReadTextFile(file), file.string(), file.stem().string()));
  }
  return cameras;
}

void WriteMrcal(const fs::path& path, const std::vector<Camera>& cameras) {
  if (path.extension() == ".cameramodel") {
    if (cameras.size() != 1) {
      ThrowInputError(path.string(), "",
                      "an mrcal .cameramodel file holds one camera, but there are " +
                          std::to_string(cameras.size()) + "; give a folder instead");
    }
    WriteFileAtomic(path, SerializeMrcalCameraModel(cameras[0]));
    return;
  }
  for (const Camera& camera : cameras) {
    WriteFileAtomic(path / (camera.name + ".cameramodel"), SerializeMrcalCameraModel(camera));
  }
}

}  // namespace

std::vector<Camera> ReadCameras(const fs::path& path, std::optional<CameraFileFormat> format) {
  std::error_code ec;
  if (!fs::exists(path, ec)) ThrowInputError(path.string(), "", "no such file or folder");
  const CameraFileFormat f = format ? *format : GuessCameraFileFormat(path);
  std::vector<Camera> cameras;
  switch (f) {
    case CameraFileFormat::kD3pJson:
      cameras = ParseCamerasJson(ReadTextFile(path), path.string());
      break;
    case CameraFileFormat::kMrcal:
      cameras = ReadMrcal(path);
      break;
    case CameraFileFormat::kColmapText:
      cameras = ReadColmapFolder(path);
      break;
    case CameraFileFormat::kOpenCvYaml:
    case CameraFileFormat::kOpenCvXml:
      cameras = ParseOpenCvStorage(ReadTextFile(path), path.string());
      break;
    case CameraFileFormat::kPose2SimToml:
      cameras = ParsePose2SimToml(ReadTextFile(path), path.string());
      break;
  }
  if (cameras.empty()) ThrowInputError(path.string(), "", "holds no cameras");
  D3P_LOG(kDebug) << "read " << cameras.size() << " cameras from " << path.string() << " ("
                  << CameraFileFormatName(f) << ")";
  return cameras;
}

void CheckCameraNames(const std::vector<Camera>& cameras, std::string_view source,
                      CameraNameUse use) {
  const bool folder = use == CameraNameUse::kFolder;
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < cameras.size(); ++i) {
    const std::string& name = cameras[i].name;
    const std::string field = "cameras[" + std::to_string(i) + "].name";
    const bool control = std::any_of(name.begin(), name.end(), [](char c) {
      return static_cast<unsigned char>(c) < 0x20 || c == 0x7F;
    });
    if (name.empty()) ThrowInputError(source, field, "every camera needs a name");
    if (folder && (name == "." || name == ".." || control ||
                   name.find_first_of("/\\") != std::string::npos)) {
      ThrowInputError(source, field, "not usable as a folder name", name);
    }
    const auto [at, fresh] = seen.emplace(folder ? ToLowerAscii(name) : name, i);
    if (!fresh) {
      ThrowInputError(
          source, field,
          std::string(folder ? "the same name (ignoring case) as" : "the same name as") +
              " cameras[" + std::to_string(at->second) + "]: each camera needs its own name",
          name);
    }
  }
}

void WriteCameras(const fs::path& path, const std::vector<Camera>& cameras,
                  std::optional<CameraFileFormat> format) {
  const CameraFileFormat f = format ? *format : GuessCameraFileFormat(path);
  if (cameras.empty()) ThrowInputError(path.string(), "", "no cameras to write");
  if (cameras.size() > MaxCamerasInFormat(f)) {
    ThrowInputError(path.string(), "",
                    std::string(CameraFileFormatName(f)) + " holds at most " +
                        std::to_string(MaxCamerasInFormat(f)) + " cameras, but there are " +
                        std::to_string(cameras.size()));
  }
  for (const Camera& camera : cameras) CheckCameraOrThrow(camera, path.string());
  switch (f) {
    case CameraFileFormat::kD3pJson:
      WriteFileAtomic(path, SerializeCamerasJson(cameras));
      break;
    case CameraFileFormat::kMrcal:
      WriteMrcal(path, cameras);
      break;
    case CameraFileFormat::kColmapText: {
      const ColmapTextModel model = SerializeColmapText(cameras);
      const fs::path folder = path.filename() == "cameras.txt" ? path.parent_path() : path;
      WriteFileAtomic(folder / "cameras.txt", model.cameras_txt);
      WriteFileAtomic(folder / "images.txt", model.images_txt);
      WriteFileAtomic(folder / "points3D.txt", model.points3d_txt);
      break;
    }
    case CameraFileFormat::kOpenCvYaml:
      WriteFileAtomic(path, SerializeOpenCvStorage(cameras, false));
      break;
    case CameraFileFormat::kOpenCvXml:
      WriteFileAtomic(path, SerializeOpenCvStorage(cameras, true));
      break;
    case CameraFileFormat::kPose2SimToml:
      WriteFileAtomic(path, SerializePose2SimToml(cameras));
      break;
  }
  D3P_LOG(kDebug) << "wrote " << cameras.size() << " cameras to " << path.string() << " ("
                  << CameraFileFormatName(f) << ")";
}

std::vector<Camera> ConvertCameraFile(const fs::path& input, const fs::path& output,
                                      std::optional<CameraFileFormat> from,
                                      std::optional<CameraFileFormat> to) {
  std::vector<Camera> cameras = ReadCameras(input, from);
  WriteCameras(output, cameras, to);
  return cameras;
}

std::string DescribeCameras(const std::vector<Camera>& cameras) {
  // Fixed six-decimal printing: show rounding noise such as -1e-13 as 0.
  auto clean = [](const Eigen::Vector3d& v) {
    return v.unaryExpr([](double x) { return std::abs(x) < 5e-7 ? 0.0 : x; }).eval();
  };
  std::ostringstream s;
  s << cameras.size() << (cameras.size() == 1 ? " camera\n" : " cameras\n");
  static constexpr const char* kNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (const Camera& c : cameras) {
    const double rad_to_deg = 180.0 / std::numbers::pi;
    const double hfov = 2 * std::atan2(c.width / 2.0, c.fx) * rad_to_deg;
    const double vfov = 2 * std::atan2(c.height / 2.0, c.fy) * rad_to_deg;
    const Eigen::Vector3d centre = clean(c.cam_from_world.InverseTranslation());
    const Eigen::Vector3d r = clean(c.cam_from_world.AngleAxis());
    const Eigen::Vector3d t = clean(c.cam_from_world.translation);
    const Eigen::Vector3d optical_axis =
        clean(c.cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ());
    s << "\n" << c.name << "\n" << std::setprecision(6) << std::fixed;
    s << "  image       " << c.width << " x " << c.height << " px, model "
      << DistortionModelName(c.model) << "\n";
    s << "  focal       fx " << c.fx << "  fy " << c.fy << " px  (field of view "
      << std::setprecision(1) << hfov << " x " << vfov << " deg)\n"
      << std::setprecision(6);
    s << "  centre      cx " << c.cx << "  cy " << c.cy << " px\n";
    if (c.model != DistortionModel::kNone) {
      s << "  distortion ";
      for (int i = 0; i < NumDistortionParams(c.model); ++i) {
        s << " " << kNames[i] << " " << std::defaultfloat << std::setprecision(8)
          << c.distortion[i];
      }
      s << std::fixed << std::setprecision(6) << "\n";
    }
    s << "  rotation    axis-angle [" << r.x() << ", " << r.y() << ", " << r.z() << "] ("
      << std::setprecision(3) << r.norm() * rad_to_deg << " deg)\n"
      << std::setprecision(6);
    s << "  translation [" << t.x() << ", " << t.y() << ", " << t.z() << "] m\n";
    s << "  centre      [" << centre.x() << ", " << centre.y() << ", " << centre.z()
      << "] m in world, looking along [" << std::setprecision(3) << optical_axis.x() << ", "
      << optical_axis.y() << ", " << optical_axis.z() << "]\n";
  }
  return s.str();
}

Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& rotation, std::string_view source,
                                std::string_view field) {
  std::string why;
  if (!IsRotationMatrix(rotation, 1e-6, &why)) {
    std::ostringstream value;
    value << std::setprecision(6)
          << rotation.format(Eigen::IOFormat(6, 0, ", ", "; ", "", "", "[", "]"));
    ThrowInputError(source, field, "not a rotation matrix: " + why, value.str());
  }
  return rotation;
}

void SetFromCameraMatrix(const Eigen::Matrix3d& k, std::string_view source, std::string_view field,
                         Camera* camera) {
  if (!k.allFinite()) ThrowInputError(source, field, "camera matrix has non-finite entries");
  if (k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1) {
    ThrowInputError(source, field, "camera matrix must have rows [fx 0 cx; 0 fy cy; 0 0 1]",
                    "row 2 = [" + FormatDouble(k(2, 0)) + ", " + FormatDouble(k(2, 1)) + ", " +
                        FormatDouble(k(2, 2)) + "]");
  }
  if (k(0, 1) != 0) ThrowInputError(source, field, "skew is not supported", FormatDouble(k(0, 1)));
  if (!(k(0, 0) > 0)) ThrowInputError(source, field, "fx must be positive", FormatDouble(k(0, 0)));
  if (!(k(1, 1) > 0)) ThrowInputError(source, field, "fy must be positive", FormatDouble(k(1, 1)));
  camera->fx = k(0, 0);
  camera->fy = k(1, 1);
  camera->cx = k(0, 2);
  camera->cy = k(1, 2);
}

void SetDistortionChecked(const std::vector<double>& coefficients, std::string_view source,
                          std::string_view field, Camera* camera, bool zeros_mean_pinhole) {
  std::vector<double> c = coefficients;
  for (double v : c) {
    if (!std::isfinite(v))
      ThrowInputError(source, field, "distortion must be finite", FormatDouble(v));
  }
  if ((c.size() == 12 || c.size() == 14) &&
      std::all_of(c.begin() + 8, c.end(), [](double v) { return v == 0.0; })) {
    c.resize(8);  // thin-prism / tilt terms present but zero
  }
  if (zeros_mean_pinhole && std::all_of(c.begin(), c.end(), [](double v) { return v == 0.0; }))
    c.clear();
  if (!DistortionModelForCount(c.size())) {
    ThrowInputError(source, field,
                    "distortion must have 0, 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 k6]])",
                    std::to_string(c.size()) + " coefficients");
  }
  camera->SetDistortion(Eigen::Map<const Eigen::VectorXd>(c.data(), c.size()));
}

int CheckedImageSize(double value, std::string_view source, std::string_view field) {
  if (!std::isfinite(value) || value < 1 || value > kMaxImageSide || value != std::floor(value)) {
    ThrowInputError(
        source, field,
        "image size must be a whole number of pixels, 1.." + std::to_string(kMaxImageSide),
        FormatDouble(value));
  }
  return static_cast<int>(value);
}

}  // namespace d3p
