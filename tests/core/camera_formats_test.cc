#include "core/camera_formats.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <opencv2/core.hpp>
#include <random>

#include "core/error.h"
#include "core/file_io.h"
#include "tests/test_support.h"

namespace d3p {
namespace {
namespace fs = std::filesystem;

// Relative closeness of two numbers: |a − b| ≤ tol · max(|a|, |b|).
::testing::AssertionResult RelativelyClose(double a, double b, double tol,
                                           const std::string& what) {
  if (std::abs(a - b) <= tol * std::max(std::abs(a), std::abs(b)))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << ": " << a << " vs " << b << " (diff " << a - b << ")";
}

// Every number of the calibration is kept: intrinsics and sizes to 1e-12
// relative, rotations to 1e-12 rad, translations to 1e-12 of their length;
// and the distortion model.
void ExpectSameCameras(const std::vector<Camera>& a, const std::vector<Camera>& b,
                       const std::string& route) {
  ASSERT_EQ(a.size(), b.size()) << route;
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(route + " camera " + a[i].name);
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].width, b[i].width);
    EXPECT_EQ(a[i].height, b[i].height);
    EXPECT_TRUE(RelativelyClose(a[i].fx, b[i].fx, 1e-12, "fx"));
    EXPECT_TRUE(RelativelyClose(a[i].fy, b[i].fy, 1e-12, "fy"));
    EXPECT_TRUE(RelativelyClose(a[i].cx, b[i].cx, 1e-12, "cx"));
    EXPECT_TRUE(RelativelyClose(a[i].cy, b[i].cy, 1e-12, "cy"));
    EXPECT_EQ(b[i].model, a[i].model);  // readers undo the writers' padding
    for (int k = 0; k < kMaxDistortionParams; ++k) {
      EXPECT_TRUE(RelativelyClose(a[i].distortion[k], b[i].distortion[k], 1e-12,
                                  "distortion " + std::to_string(k)));
    }
    const double angle = a[i].cam_from_world.rotation.angularDistance(b[i].cam_from_world.rotation);
    EXPECT_LT(angle, 1e-12);
    const Eigen::Vector3d& ta = a[i].cam_from_world.translation;
    EXPECT_LE((ta - b[i].cam_from_world.translation).norm(), 1e-12 * ta.norm());
  }
}

void ExpectSameProjections(const std::vector<Camera>& a, const std::vector<Camera>& b,
                           const std::string& route) {
  std::mt19937 rng(99);
  for (size_t i = 0; i < a.size(); ++i) {
    for (int j = 0; j < 20; ++j) {
      const Eigen::Vector3d p = test::RandomVisiblePoint(rng, a[i]);
      EXPECT_LT((ProjectWorldPoint(a[i], p) - ProjectWorldPoint(b[i], p)).norm(), 1e-9) << route;
    }
  }
}

fs::path PathFor(const fs::path& dir, CameraFileFormat format, const std::string& stem) {
  switch (format) {
    case CameraFileFormat::kD3pJson:
      return dir / (stem + ".json");
    case CameraFileFormat::kMrcal:
      return dir / (stem + "_mrcal");
    case CameraFileFormat::kColmapText:
      return dir / (stem + "_colmap");
    case CameraFileFormat::kOpenCvYaml:
      return dir / (stem + ".yml");
    case CameraFileFormat::kOpenCvXml:
      return dir / (stem + ".xml");
    case CameraFileFormat::kPose2SimToml:
      return dir / (stem + ".toml");
  }
  return {};
}

std::vector<Camera> ThroughFormat(const std::vector<Camera>& cameras, CameraFileFormat format,
                                  const fs::path& dir, const std::string& stem) {
  const fs::path path = PathFor(dir, format, stem);
  WriteCameras(path, cameras, format);
  return ReadCameras(path, format);
}

TEST(CameraFormats, EveryPairOfFormatsRoundTripsARig) {
  std::mt19937 rng(21);
  test::ScratchDir dir;
  for (int rig_size : {2, 4}) {
    const std::vector<Camera> rig = test::RandomRig(rng, rig_size);
    for (CameraFileFormat a : kAllCameraFileFormats) {
      if (rig.size() > MaxCamerasInFormat(a)) continue;
      for (CameraFileFormat b : kAllCameraFileFormats) {
        if (rig.size() > MaxCamerasInFormat(b)) continue;
        const std::string route = std::string(CameraFileFormatName(a)) + " → " +
                                  std::string(CameraFileFormatName(b)) + " → " +
                                  std::string(CameraFileFormatName(a));
        const std::string stem = std::to_string(rig_size) + "_" +
                                 std::string(CameraFileFormatName(a)) + "_" +
                                 std::string(CameraFileFormatName(b));
        const auto in_a = ThroughFormat(rig, a, dir.path(), stem + "_1");
        const auto in_b = ThroughFormat(in_a, b, dir.path(), stem + "_2");
        const auto back = ThroughFormat(in_b, a, dir.path(), stem + "_3");
        ExpectSameCameras(rig, in_b, route);
        ExpectSameCameras(rig, back, route);
        ExpectSameProjections(rig, back, route);
      }
    }
  }
}

TEST(CameraFormats, OpenCvSampleCalibrationSurvivesEveryFormatExactly) {
  const auto data = test::DataDir();
  if (!data) GTEST_SKIP() << "shared data folder absent (set D3P_DATA_DIR)";
  const fs::path sample = *data / "opencv_stereo/opencv_samples_data/left_intrinsics.yml";
  if (!fs::exists(sample)) GTEST_SKIP() << sample << " absent";
  const std::vector<Camera> original = ReadCameras(sample);
  ASSERT_EQ(original.size(), 1u);
  // OpenCV's own numbers, as printed in the file.
  EXPECT_EQ(original[0].fx, 5.3591573396163199e+02);
  EXPECT_EQ(original[0].cx, 3.4228315473308373e+02);
  EXPECT_EQ(original[0].distortion[4], 2.3839153080878486e-01);
  EXPECT_EQ(original[0].model, DistortionModel::kOpenCV5);
  EXPECT_EQ(original[0].width, 640);
  test::ScratchDir dir;
  for (CameraFileFormat format : kAllCameraFileFormats) {
    SCOPED_TRACE(std::string(CameraFileFormatName(format)));
    const auto through = ThroughFormat(original, format, dir.path(), "sample");
    const fs::path back_path = dir / ("back_" + std::string(CameraFileFormatName(format)) + ".yml");
    WriteCameras(back_path, through, CameraFileFormat::kOpenCvYaml);
    const auto back = ReadCameras(back_path);
    ASSERT_EQ(back.size(), 1u);
    // Bit-exact: shortest round-trip printing everywhere.
    EXPECT_EQ(back[0].fx, original[0].fx);
    EXPECT_EQ(back[0].fy, original[0].fy);
    EXPECT_EQ(back[0].cx, original[0].cx);
    EXPECT_EQ(back[0].cy, original[0].cy);
    EXPECT_EQ(back[0].distortion, original[0].distortion);
    EXPECT_EQ(back[0].width, original[0].width);
    EXPECT_EQ(back[0].height, original[0].height);
    EXPECT_EQ(back[0].cam_from_world.translation, original[0].cam_from_world.translation);
    EXPECT_EQ(back[0].cam_from_world.rotation.coeffs(),
              original[0].cam_from_world.rotation.coeffs());
    EXPECT_EQ(back[0].model, original[0].model);
  }
  const std::string summary = DescribeCameras(original);
  EXPECT_NE(summary.find("640 x 480"), std::string::npos);
  EXPECT_NE(summary.find("fx 535.915734"), std::string::npos);
  EXPECT_NE(summary.find("k3 0.23839153"), std::string::npos);
}

TEST(CameraFormats, ReadsOpenCvsCharucoTutorialCalibration) {
  const auto data = test::DataDir();
  if (!data) GTEST_SKIP() << "shared data folder absent (set D3P_DATA_DIR)";
  const fs::path file = *data / "opencv_stereo/aruco_charuco/tutorial_camera_charuco.yml";
  if (!fs::exists(file)) GTEST_SKIP() << file << " absent";
  const auto cameras = ReadCameras(file);
  ASSERT_EQ(cameras.size(), 1u);
  // Values as SOURCE.md gives them: fx 452.51, fy 456.77, cx 317.70, cy 277.75, k3 2.954.
  EXPECT_NEAR(cameras[0].fx, 452.51, 0.01);
  EXPECT_NEAR(cameras[0].fy, 456.77, 0.01);
  EXPECT_NEAR(cameras[0].cx, 317.70, 0.01);
  EXPECT_NEAR(cameras[0].cy, 277.75, 0.01);
  EXPECT_EQ(cameras[0].model, DistortionModel::kOpenCV5);
  EXPECT_NEAR(cameras[0].distortion[4], 2.954, 1e-3);
}

TEST(CameraFormats, StereoLayoutUsesOpenCvsRelativePose) {
  std::mt19937 rng(5);
  const std::vector<Camera> rig = test::RandomRig(rng, 2);
  const std::string text = SerializeOpenCvStorage(rig, false);
  EXPECT_NE(text.find("M1"), std::string::npos);
  EXPECT_NE(text.find("D2"), std::string::npos);
  // Read R and T back with OpenCV itself: they map camera-1 points into camera 2.
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Mat r, t;
  fs["R"] >> r;
  fs["T"] >> t;
  const Eigen::Vector3d p1(0.2, -0.1, 3.0);
  const Eigen::Vector3d world = rig[0].cam_from_world.Inverse() * p1;
  const Eigen::Vector3d p2 = rig[1].cam_from_world * world;
  Eigen::Vector3d mapped;
  for (int i = 0; i < 3; ++i) {
    mapped[i] = r.at<double>(i, 0) * p1.x() + r.at<double>(i, 1) * p1.y() +
                r.at<double>(i, 2) * p1.z() + t.at<double>(i);
  }
  EXPECT_LT((mapped - p2).norm(), 1e-12);
}

TEST(CameraFormats, ColmapShiftsThePrincipalPointByHalfAPixel) {
  std::mt19937 rng(6);
  std::vector<Camera> rig = {test::RandomCamera(rng, DistortionModel::kNone, "a")};
  rig[0].fy = rig[0].fx;
  const ColmapTextModel model = SerializeColmapText(rig);
  std::istringstream lines(model.cameras_txt);
  std::string line;
  while (std::getline(lines, line) && line[0] == '#') {
  }
  std::istringstream words(line);
  std::string id, name;
  int w, h;
  double f, cx, cy;
  words >> id >> name >> w >> h >> f >> cx >> cy;
  EXPECT_EQ(name, "SIMPLE_PINHOLE");
  EXPECT_DOUBLE_EQ(cx, rig[0].cx + 0.5);
  EXPECT_DOUBLE_EQ(cy, rig[0].cy + 0.5);
}

TEST(CameraFormats, ColmapAcceptsAndRewritesOurModel) {
  if (!test::HaveProgram("colmap"))
    GTEST_SKIP() << "colmap not installed (scripts/setup installs it)";
  std::mt19937 rng(31);
  const std::vector<Camera> rig = test::RandomRig(rng, 4);
  test::ScratchDir dir;
  WriteCameras(dir / "ours", rig, CameraFileFormat::kColmapText);
  fs::create_directories(dir / "bin");
  fs::create_directories(dir / "txt");
  const auto to_bin = test::RunShell(
      "QT_QPA_PLATFORM=offscreen colmap model_converter --input_path '" + (dir / "ours").string() +
      "' --output_path '" + (dir / "bin").string() + "' --output_type BIN");
  ASSERT_EQ(to_bin.exit_code, 0) << to_bin.output;
  const auto to_txt = test::RunShell(
      "QT_QPA_PLATFORM=offscreen colmap model_converter --input_path '" + (dir / "bin").string() +
      "' --output_path '" + (dir / "txt").string() + "' --output_type TXT");
  ASSERT_EQ(to_txt.exit_code, 0) << to_txt.output;
  ExpectSameCameras(rig, ReadCameras(dir / "txt", CameraFileFormat::kColmapText),
                    "colmap model_converter");
}

TEST(CameraFormats, MrcalProjectsOurModelsLikeWeDo) {
  if (!test::HaveProgram("/usr/bin/python3") ||
      test::RunShell("/usr/bin/python3 -c 'import mrcal'").exit_code != 0) {
    GTEST_SKIP() << "python3-mrcal not installed (scripts/setup installs it)";
  }
  std::mt19937 rng(41);
  const std::vector<Camera> rig = test::RandomRig(rng, 4);
  test::ScratchDir dir;
  WriteCameras(dir / "models", rig, CameraFileFormat::kMrcal);
  for (const Camera& camera : rig) {
    std::ostringstream points;
    points << std::setprecision(17);
    std::vector<Eigen::Vector3d> world;
    for (int j = 0; j < 10; ++j) {
      world.push_back(test::RandomVisiblePoint(rng, camera));
      points << (j ? "," : "") << "[" << world.back().x() << "," << world.back().y() << ","
             << world.back().z() << "]";
    }
    // mrcal maps reference (world) points into the camera with extrinsics, then projects.
    const std::string script =
        "import mrcal, numpy as np\n"
        "m = mrcal.cameramodel('" +
        (dir / "models" / (camera.name + ".cameramodel")).string() +
        "')\n"
        "p = np.array([" +
        points.str() +
        "], dtype=float)\n"
        "q = mrcal.project(mrcal.transform_point_rt(m.extrinsics_rt_fromref(), p), "
        "*m.intrinsics())\n"
        "print(' '.join(repr(float(v)) for v in q.ravel()))\n";
    WriteFileAtomic(dir / "project.py", script);
    const auto result = test::RunShell("/usr/bin/python3 '" + (dir / "project.py").string() + "'");
    ASSERT_EQ(result.exit_code, 0) << result.output;
    std::istringstream in(result.output);
    for (const Eigen::Vector3d& p : world) {
      Eigen::Vector2d q;
      in >> q.x() >> q.y();
      EXPECT_LT((ProjectWorldPoint(camera, p) - q).norm(), 1e-9)
          << camera.name << " " << DistortionModelName(camera.model);
    }
  }
}

TEST(CameraFormats, ReadsAModelWrittenByMrcal) {
  if (test::RunShell("/usr/bin/python3 -c 'import mrcal'").exit_code != 0) {
    GTEST_SKIP() << "python3-mrcal not installed (scripts/setup installs it)";
  }
  test::ScratchDir dir;
  const fs::path path = dir / "cam.cameramodel";
  const auto result = test::RunShell(
      "/usr/bin/python3 -c \"import mrcal, numpy as np; m = "
      "mrcal.cameramodel(intrinsics=('LENSMODEL_OPENCV8', "
      "np.array([1000., 1001., 639.5, 479.5, -0.2, 0.05, 1e-3, -2e-3, 0.01, 0.02, 0.003, 0.004])), "
      "imagersize=(1280, 960), extrinsics_rt_fromref=np.array([0.1, -0.2, 0.3, 1.0, 2.0, 3.0])); "
      "m.write('" +
      path.string() + "')\"");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const auto cameras = ReadCameras(path);
  ASSERT_EQ(cameras.size(), 1u);
  const Camera& c = cameras[0];
  EXPECT_EQ(c.name, "cam");
  EXPECT_EQ(c.model, DistortionModel::kOpenCV8);
  EXPECT_EQ(c.width, 1280);
  EXPECT_DOUBLE_EQ(c.fy, 1001.0);
  EXPECT_DOUBLE_EQ(c.distortion[7], 0.004);
  EXPECT_LT((c.cam_from_world.AngleAxis() - Eigen::Vector3d(0.1, -0.2, 0.3)).norm(), 1e-12);
  EXPECT_LT((c.cam_from_world.translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}

TEST(CameraFormats, GuessesFormatsFromNames) {
  EXPECT_EQ(GuessCameraFileFormat("a/cameras.json"), CameraFileFormat::kD3pJson);
  EXPECT_EQ(GuessCameraFileFormat("x.cameramodel"), CameraFileFormat::kMrcal);
  EXPECT_EQ(GuessCameraFileFormat("x.YAML"), CameraFileFormat::kOpenCvYaml);
  EXPECT_EQ(GuessCameraFileFormat("x.xml"), CameraFileFormat::kOpenCvXml);
  EXPECT_EQ(GuessCameraFileFormat("Calib.toml"), CameraFileFormat::kPose2SimToml);
  EXPECT_EQ(GuessCameraFileFormat("sparse/0/cameras.txt"), CameraFileFormat::kColmapText);
  EXPECT_THROW(GuessCameraFileFormat("x.png"), Error);
  for (CameraFileFormat f : kAllCameraFileFormats) {
    EXPECT_EQ(ParseCameraFileFormat(CameraFileFormatName(f)), f);
  }
}

TEST(CameraFormats, RefusesMoreCamerasThanAFormatHolds) {
  std::mt19937 rng(7);
  test::ScratchDir dir;
  const auto rig = test::RandomRig(rng, 3);
  try {
    WriteCameras(dir / "x.yml", rig);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteCameras(dir / "one.cameramodel", rig), Error);
  EXPECT_FALSE(fs::exists(dir / "x.yml"));
}

}  // namespace
}  // namespace d3p
