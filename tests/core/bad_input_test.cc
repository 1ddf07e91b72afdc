// Every reader rejects malformed input with d3p::Error naming the file, the
// field (or line) and the value: truncation, wrong types, NaN/inf, missing
// fields, negative focal lengths, wrong matrix sizes, non-rotations.

#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/keypoints.h"
#include "core/session.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

struct BadCase {
  std::string name;
  std::string text;
  std::vector<std::string> expected;  // substrings the message must contain
};

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the good text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

void ExpectAllRejected(const std::vector<BadCase>& cases,
                       const std::function<void(const std::string&)>& parse) {
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      parse(c.text);
      ADD_FAILURE() << "accepted bad input: " << c.name;
    } catch (const Error& e) {
      const std::string message = e.what();
      for (const std::string& s : c.expected) {
        EXPECT_NE(message.find(s), std::string::npos) << "message lacks '" << s << "': " << message;
      }
    }
  }
}

std::vector<Camera> OneCamera() {
  std::mt19937 rng(1);
  Camera c = test::RandomCamera(rng, DistortionModel::kOpenCV5, "cam0");
  c.fx = 1400.5;
  c.fy = 1401.25;
  c.width = 1920;
  c.height = 1200;
  return {c};
}

TEST(BadInput, CamerasJson) {
  const std::string good = SerializeCamerasJson(OneCamera());
  ASSERT_NO_THROW(ParseCamerasJson(good, "cams.json"));
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.size() / 2), {"cams.json", "invalid JSON", "line"}},
      {"empty", "", {"cams.json"}},
      {"negative focal", Replace(good, "1400.5", "-1400.5"), {"cams.json", "fx", "-1400.5"}},
      {"wrong type",
       Replace(good, "1400.5", "\"big\""),
       {"cams.json", "cameras[0].focal[0]", "\"big\""}},
      {"missing field",
       Replace(good, "\"principal_point\"", "\"pp\""),
       {"cams.json", "cameras[0].principal_point", "missing"}},
      {"wrong size",
       Replace(good, "\"image_size\": [\n        1920,", "\"image_size\": ["),
       {"cameras[0].image_size", "expected 2 numbers"}},
      {"bad model", Replace(good, "\"opencv5\"", "\"fisheye9\""), {"cameras[0].model", "fisheye9"}},
      {"not a unit quaternion",
       Replace(good, "\"rotation_wxyz\": [\n          ", "\"rotation_wxyz\": [\n          7"),
       {"rotation_wxyz", "unit norm"}},
      {"fractional size", Replace(good, "1920", "1920.5"), {"image_size[0]", "1920.5"}},
      {"wrong tag", Replace(good, "d3p.cameras", "d3p.poses"), {"format", "d3p.poses"}},
  };
  ExpectAllRejected(cases, [](const std::string& t) { ParseCamerasJson(t, "cams.json"); });
}

TEST(BadInput, JsonRejectsNanAndInfinity) {
  const std::string good = SerializeCamerasJson(OneCamera());
  ExpectAllRejected({{"NaN", Replace(good, "1400.5", "NaN"), {"cams.json", "invalid JSON"}},
                     {"huge", Replace(good, "1400.5", "1e999"), {"cams.json"}}},
                    [](const std::string& t) { ParseCamerasJson(t, "cams.json"); });
}

TEST(BadInput, MrcalCameraModel) {
  const std::string good = SerializeMrcalCameraModel(OneCamera()[0]);
  ASSERT_NO_THROW(ParseMrcalCameraModel(good, "c.cameramodel", "c"));
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.size() / 2), {"c.cameramodel", "line"}},
      {"negative focal",
       Replace(good, "[ 1400.5", "[ -1400.5"),
       {"c.cameramodel", "fx", "-1400.5"}},
      {"unknown lens",
       Replace(good, "LENSMODEL_OPENCV5", "LENSMODEL_CAHVOR"),
       {"lensmodel", "LENSMODEL_CAHVOR"}},
      {"wrong count", Replace(good, "[ 1400.5,", "["), {"intrinsics", "expected 9 numbers"}},
      {"nan", Replace(good, "1400.5", "nan"), {"c.cameramodel", "nan"}},
      {"inf", Replace(good, "1400.5", "1e999"), {"intrinsics[0]", "finite"}},
      {"missing imagersize", Replace(good, "'imagersize'", "'size'"), {"imagersize", "missing"}},
      {"string for number", Replace(good, "[ 1400.5", "[ 'x'"), {"intrinsics[0]", "\"x\""}},
      {"deep nesting", std::string(100, '['), {"c.cameramodel", "nesting"}},
  };
  ExpectAllRejected(cases,
                    [](const std::string& t) { ParseMrcalCameraModel(t, "c.cameramodel", "c"); });
}

TEST(BadInput, ColmapText) {
  const ColmapTextModel good = SerializeColmapText(OneCamera());
  ASSERT_NO_THROW(ParseColmapText(good.cameras_txt, good.images_txt, "model"));
  const std::vector<BadCase> camera_cases = {
      {"unknown model",
       Replace(good.cameras_txt, "FULL_OPENCV", "FISHEYE"),
       {"model/cameras.txt:4", "MODEL", "FISHEYE"}},
      {"negative focal",
       Replace(good.cameras_txt, " 1400.5 ", " -1400.5 "),
       {"cameras.txt:4", "fx", "-1400.5"}},
      {"not a number",
       Replace(good.cameras_txt, " 1400.5 ", " abc "),
       {"cameras.txt:4", "PARAMS[0]", "abc"}},
      {"nan", Replace(good.cameras_txt, " 1400.5 ", " nan "), {"cameras.txt:4", "nan"}},
      {"truncated line",
       good.cameras_txt.substr(0, good.cameras_txt.size() - 30),
       {"cameras.txt:4", "parameters"}},
  };
  ExpectAllRejected(camera_cases,
                    [&](const std::string& t) { ParseColmapText(t, good.images_txt, "model"); });
  const std::vector<BadCase> image_cases = {
      {"unknown camera id",
       Replace(good.images_txt, " 1 cam0", " 7 cam0"),
       {"images.txt:5", "CAMERA_ID", "7"}},
      {"not a quaternion", Replace(good.images_txt, "1 0.", "1 5."), {"images.txt:5", "unit norm"}},
      {"truncated", good.images_txt.substr(0, good.images_txt.size() - 12), {"images.txt:5"}},
  };
  ExpectAllRejected(image_cases,
                    [&](const std::string& t) { ParseColmapText(good.cameras_txt, t, "model"); });
}

TEST(BadInput, OpenCvStorage) {
  for (bool xml : {false, true}) {
    SCOPED_TRACE(xml ? "xml" : "yaml");
    const std::string good = SerializeOpenCvStorage(OneCamera(), xml);
    ASSERT_NO_THROW(ParseOpenCvStorage(good, "c.yml"));
    std::vector<BadCase> cases = {
        {"truncated", good.substr(0, good.size() / 2), {"c.yml"}},
        {"missing matrix",
         ReplaceAll(good, "camera_matrix", "camera_matrx"),
         {"c.yml", "camera_matrix", "missing"}},
        {"negative focal",
         Replace(good, "1.4005000000000000e+03", "-1.4005000000000000e+03"),
         {"c.yml", "camera_matrix", "fx", "-1400.5"}},
        {"missing size",
         ReplaceAll(good, "image_width", "image_wide"),
         {"c.yml", "image_width", "missing"}},
    };
    if (!xml) {
      cases.push_back({"wrong matrix size",
                       Replace(good, "rows: 3\n   cols: 3", "rows: 1\n   cols: 9"),
                       {"c.yml", "camera_matrix", "3x3", "1x9"}});
      cases.push_back({"wrong distortion count",
                       Replace(good, "rows: 1\n   cols: 5", "rows: 1\n   cols: 3"),
                       {"c.yml"}});
      cases.push_back(
          {"huge matrix",
           Replace(good, "rows: 3\n   cols: 3", "rows: 4294967296\n   cols: 4294967296"),
           {"c.yml", "camera_matrix", "out of range"}});
    }
    ExpectAllRejected(cases, [](const std::string& t) { ParseOpenCvStorage(t, "c.yml"); });
  }
  // Not a rotation, NaN entries, wrong distortion count, in the stereo layout.
  std::mt19937 rng(2);
  const std::string stereo = SerializeOpenCvStorage(test::RandomRig(rng, 2), false);
  const size_t r_at = stereo.find("\nR: ");
  ASSERT_NE(r_at, std::string::npos);
  std::string not_rotation = stereo;
  const size_t data_at = not_rotation.find("data: [ ", r_at) + 8;
  not_rotation.insert(data_at, "2");
  ExpectAllRejected({{"not a rotation", not_rotation, {"c.yml", "R", "not a rotation"}},
                     {"nan", Replace(stereo, "data: [ ", "data: [ .nan, "), {"c.yml"}}},
                    [](const std::string& t) { ParseOpenCvStorage(t, "c.yml"); });
}

TEST(BadInput, Pose2SimToml) {
  const std::string good = SerializePose2SimToml(OneCamera());
  ASSERT_NO_THROW(ParsePose2SimToml(good, "Calib.toml"));
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.find("matrix") + 12), {"Calib.toml", "line"}},
      {"negative focal",
       Replace(good, "[ 1400.5", "[ -1400.5"),
       {"Calib.toml", "cam_01.matrix", "fx", "-1400.5"}},
      {"missing rotation",
       Replace(good, "rotation =", "rot ="),
       {"Calib.toml", "cam_01.rotation", "missing"}},
      {"wrong matrix size",
       Replace(good, "[ 0, 0, 1]]", "[ 0, 0]]"),
       {"cam_01.matrix[2]", "expected 3 numbers"}},
      {"nan", Replace(good, "[ 1400.5", "[ nan"), {"Calib.toml", "cam_01.matrix[0][0]", "finite"}},
      {"inf", Replace(good, "[ 1400.5", "[ inf"), {"cam_01.matrix[0][0]", "inf"}},
      {"wrong type", Replace(good, "size = [", "size = \"big\" #"), {"cam_01.size", "big"}},
      {"fisheye",
       Replace(good, "fisheye = false", "fisheye = true"),
       {"cam_01.fisheye", "not supported"}},
      {"bad distortion count",
       Replace(good, "distortions = [ ", "distortions = [ 0.1, "),
       {"cam_01.distortions", "6 coefficients"}},
      {"skew", Replace(good, "[ 1400.5, 0,", "[ 1400.5, 0.5,"), {"cam_01.matrix", "skew", "0.5"}},
  };
  ExpectAllRejected(cases, [](const std::string& t) { ParsePose2SimToml(t, "Calib.toml"); });
}

TEST(BadInput, OpenPoseJson) {
  OpenPoseFrame frame;
  frame.layout = KeypointLayout::kBody25;
  frame.people.push_back({3, std::vector<Keypoint2D>(25, Keypoint2D{100.5, 200.25, 0.75})});
  const std::string good = SerializeOpenPoseJson(frame);
  ASSERT_NO_THROW(ParseOpenPoseJson(good, "000001.json"));
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.size() / 2), {"000001.json", "invalid JSON"}},
      {"no people",
       Replace(good, "\"people\"", "\"persons\""),
       {"000001.json", "people", "missing"}},
      {"not a multiple of 3",
       Replace(good, "[100.5,", "["),
       {"people[0].pose_keypoints_2d", "multiple of 3"}},
      {"wrong type", Replace(good, "100.5", "\"a\""), {"people[0].pose_keypoints_2d[0]", "\"a\""}},
      {"negative confidence",
       Replace(good, "0.75", "-0.75"),
       {"people[0].pose_keypoints_2d[2]", "-0.75"}},
  };
  ExpectAllRejected(cases, [](const std::string& t) { ParseOpenPoseJson(t, "000001.json"); });
  ExpectAllRejected(
      {{"wrong layout", good, {"expected 18 keypoints", "coco18"}}},
      [](const std::string& t) { ParseOpenPoseJson(t, "000001.json", KeypointLayout::kCoco18); });
}

TEST(BadInput, CocoKeypointsJson) {
  CocoImageKeypoints image;
  image.image_id = 5;
  image.file_name = "a.jpg";
  image.people.push_back({-1, std::vector<Keypoint2D>(17, Keypoint2D{10.5, 20.5, 1.0})});
  const std::string good = SerializeCocoKeypointsJson({image});
  ASSERT_NO_THROW(ParseCocoKeypointsJson(good, "coco.json"));
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.size() - 10), {"coco.json", "invalid JSON"}},
      {"wrong count",
       Replace(good, "10.5,", ""),
       {"annotations[0].keypoints", "expected 51 numbers"}},
      {"missing image id",
       Replace(good, "\"image_id\"", "\"img\""),
       {"annotations[0].image_id", "missing"}},
  };
  ExpectAllRejected(cases, [](const std::string& t) { ParseCocoKeypointsJson(t, "coco.json"); });
}

TEST(BadInput, SessionManifest) {
  test::ScratchDir dir;
  Session::Create(dir / "s", {});
  const std::string good = ReadTextFile(dir / "s" / "session.json");
  const std::vector<BadCase> cases = {
      {"truncated", good.substr(0, good.size() / 2), {"session.json", "invalid JSON"}},
      {"bad frame rate",
       Replace(good, "\"frame_rate\": 50.0", "\"frame_rate\": -5"),
       {"session.json", "frame_rate", "-5"}},
      {"duplicate camera",
       Replace(good, "\"cam1\"", "\"cam0\""),
       {"session.json", "cameras[1]", "duplicate"}},
      {"missing history",
       Replace(good, "\"history\"", "\"hist\""),
       {"session.json", "history", "missing"}},
  };
  ExpectAllRejected(cases, [&](const std::string& t) {
    WriteFileAtomic(dir / "bad" / "session.json", t);
    Session::Open(dir / "bad");
  });
}

TEST(BadInput, ReadersNameMissingFiles) {
  try {
    ReadCameras("/nonexistent/cameras.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cameras.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace d3p
