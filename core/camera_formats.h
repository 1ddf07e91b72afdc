#pragma once

// Reading and writing camera calibrations in the formats the studio meets.
// Every reader validates what it reads (finite numbers, positive focal
// lengths and sizes, proper rotations, matrix sizes) and throws d3p::Error
// naming the file, the field and the value. Writers write atomically and
// print numbers in their shortest exact form, so round trips are lossless.
//
// Conventions are converted at the boundary: COLMAP puts the centre of the
// top-left pixel at (0.5, 0.5), d3p (like OpenCV, mrcal, Pose2Sim) at (0, 0).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera.h"

namespace d3p {

enum class CameraFileFormat {
  kD3pJson,     // d3p cameras.json (docs/formats.md)
  kMrcal,       // mrcal .cameramodel: one file per camera, or a folder of them
  kColmapText,  // COLMAP text model folder: cameras.txt + images.txt (+ points3D.txt)
  kOpenCvYaml,  // OpenCV FileStorage YAML: camera_matrix/distortion_coefficients or M1 D1 M2 D2 R T
  kOpenCvXml,   // the same in FileStorage XML
  kPose2SimToml,  // Pose2Sim calibration TOML ([cam_xx] tables)
};

inline constexpr CameraFileFormat kAllCameraFileFormats[] = {
    CameraFileFormat::kD3pJson,    CameraFileFormat::kMrcal,     CameraFileFormat::kColmapText,
    CameraFileFormat::kOpenCvYaml, CameraFileFormat::kOpenCvXml, CameraFileFormat::kPose2SimToml};

// "d3p", "mrcal", "colmap", "opencv-yaml", "opencv-xml", "pose2sim".
std::string_view CameraFileFormatName(CameraFileFormat format);
std::optional<CameraFileFormat> ParseCameraFileFormat(std::string_view name);
// How many cameras a format can hold (mrcal: any, as a folder; OpenCV: 1 or 2).
size_t MaxCamerasInFormat(CameraFileFormat format);

// From the extension or, for folders, the files inside; throws when unclear.
CameraFileFormat GuessCameraFileFormat(const std::filesystem::path& path);

std::vector<Camera> ReadCameras(const std::filesystem::path& path,
                                std::optional<CameraFileFormat> format = std::nullopt);
// Writes atomically. For mrcal with several cameras, and for COLMAP, `path` is a folder.
void WriteCameras(const std::filesystem::path& path, const std::vector<Camera>& cameras,
                  std::optional<CameraFileFormat> format = std::nullopt);

// Reads `input` and writes `output`, each in its given or guessed format;
// returns the cameras converted.
std::vector<Camera> ConvertCameraFile(const std::filesystem::path& input,
                                      const std::filesystem::path& output,
                                      std::optional<CameraFileFormat> from = std::nullopt,
                                      std::optional<CameraFileFormat> to = std::nullopt);

// Readable multi-line summary (intrinsics, distortion, pose, centre, field of view).
// What a command does with camera names.
enum class CameraNameUse {
  kMatch,   // matches keypoint entries by them: every name non-empty and unique
  kFolder,  // names a folder after each: also distinct ignoring case (as some file systems
            // compare) and no '/', '\\', control characters, "." or ".."
};
// Throws naming `source`, the camera and the name.
void CheckCameraNames(const std::vector<Camera>& cameras, std::string_view source,
                      CameraNameUse use);

std::string DescribeCameras(const std::vector<Camera>& cameras);

// In-memory codecs, one per format; `source` names the file in error messages.
std::vector<Camera> ParseCamerasJson(std::string_view text, std::string_view source);
std::string SerializeCamerasJson(const std::vector<Camera>& cameras);

Camera ParseMrcalCameraModel(std::string_view text, std::string_view source, std::string name);
std::string SerializeMrcalCameraModel(const Camera& camera);

struct ColmapTextModel {
  std::string cameras_txt;
  std::string images_txt;
  std::string points3d_txt;
};
std::vector<Camera> ParseColmapText(std::string_view cameras_txt, std::string_view images_txt,
                                    std::string_view source);
ColmapTextModel SerializeColmapText(const std::vector<Camera>& cameras);

std::vector<Camera> ParseOpenCvStorage(std::string_view text, std::string_view source);
std::string SerializeOpenCvStorage(const std::vector<Camera>& cameras, bool xml);

std::vector<Camera> ParsePose2SimToml(std::string_view text, std::string_view source);
std::string SerializePose2SimToml(const std::vector<Camera>& cameras);

// Shared by the codecs: a 3x3 rotation matrix check that throws naming `field`.
Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& rotation, std::string_view source,
                                std::string_view field);
// K = [fx 0 cx; 0 fy cy; 0 0 1] → fx fy cx cy into `camera`; throws on skew or a bad last row.
void SetFromCameraMatrix(const Eigen::Matrix3d& k, std::string_view source, std::string_view field,
                         Camera* camera);
// A distortion vector of 0, 4, 5, 8 (or 12/14 with zero tail) coefficients.
// Formats that cannot say "no distortion" (OpenCV, Pose2Sim) store four zeros;
// their readers pass zeros_mean_pinhole so that all-zero vectors read as pinhole.
void SetDistortionChecked(const std::vector<double>& coefficients, std::string_view source,
                          std::string_view field, Camera* camera, bool zeros_mean_pinhole = false);
// Image size given as numbers (possibly floats like 1920.0) → positive ints.
int CheckedImageSize(double value, std::string_view source, std::string_view field);

}  // namespace d3p
