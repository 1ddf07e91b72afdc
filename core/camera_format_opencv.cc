// OpenCV FileStorage (YAML or XML), written with cv::FileStorage and read
// through ParseOpenCvStorageTree. Two layouts:
//  - one camera: camera_matrix, distortion_coefficients, image_width, image_height
//    (+ d3p's optional camera_name, cam_from_world_R, cam_from_world_T);
//  - a stereo pair as written by OpenCV's stereo_calib: M1 D1 M2 D2 R T, where
//    (R, T) maps camera-1 points into camera 2 (+ image_width/height, and d3p's
//    optional camera_names, cam1_from_world_R/T, image_width2/height2).

#include <Eigen/Core>  // before opencv2/core/eigen.hpp, which needs it
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/camera_formats.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/opencv_storage_tree.h"

namespace d3p {
namespace {

// Field access on the parsed tree; errors name the file and the key.
class StorageReader {
 public:
  StorageReader(nlohmann::json tree, std::string source)
      : tree_(std::move(tree)), root_(std::move(source)) {}

  bool Has(const std::string& key) const { return tree_.contains(key); }

  // An opencv-matrix {rows, cols, dt, data}, or a plain list read as a column.
  Eigen::MatrixXd Matrix(const std::string& key, int rows, int cols) const {
    const JsonField at = root_[key];
    const nlohmann::json& node = RequireMember(tree_, key, root_);
    Eigen::MatrixXd m;
    if (node.is_array()) {
      const auto values = ReadDoubleArray(node, at);
      m = Eigen::Map<const Eigen::VectorXd>(values.data(), values.size());
    } else {
      if (!node.is_object()) at.Fail("expected an opencv-matrix", &node);
      const int64_t r = ReadInteger(RequireMember(node, "rows", at), at["rows"]);
      const int64_t c = ReadInteger(RequireMember(node, "cols", at), at["cols"]);
      if (r < 0 || c < 0 || r > 1024 || c > 1024 || r * c > 1024)
        at.Fail("matrix size out of range", &node);
      nlohmann::json data = RequireMember(node, "data", at);
      if (!data.is_array()) data = nlohmann::json::array({data});
      const auto values = ReadDoubleArray(data, at["data"], static_cast<size_t>(r * c));
      m = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          values.data(), r, c);
    }
    if (m.size() == 0) at.Fail("matrix is empty");
    if (rows > 0 && (m.rows() != rows || m.cols() != cols)) {
      at.Fail("expected a " + std::to_string(rows) + "x" + std::to_string(cols) +
              " matrix, found " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
    }
    return m;
  }

  std::vector<double> Vector(const std::string& key) const {
    const Eigen::MatrixXd m = Matrix(key, 0, 0);
    if (m.rows() != 1 && m.cols() != 1) {
      root_[key].Fail("expected a row or column vector, found " + std::to_string(m.rows()) + "x" +
                      std::to_string(m.cols()));
    }
    return std::vector<double>(m.data(), m.data() + m.size());
  }

  double Number(const std::string& key) const {
    return ReadFiniteDouble(RequireMember(tree_, key, root_), root_[key]);
  }

  std::optional<std::string> String(const std::string& key) const {
    if (!Has(key)) return std::nullopt;
    return ReadString(tree_[key], root_[key]);
  }

  std::vector<std::string> Strings(const std::string& key) const {
    std::vector<std::string> out;
    if (!Has(key)) return out;
    const nlohmann::json& list = RequireArray(tree_[key], root_[key]);
    for (size_t i = 0; i < list.size(); ++i) out.push_back(ReadString(list[i], root_[key][i]));
    return out;
  }

  Camera Intrinsics(const std::string& k_key, const std::string& d_key, const std::string& w_key,
                    const std::string& h_key) const {
    Camera c;
    SetFromCameraMatrix(Matrix(k_key, 3, 3), source(), k_key, &c);
    SetDistortionChecked(Vector(d_key), source(), d_key, &c, /*zeros_mean_pinhole=*/true);
    c.width = CheckedImageSize(Number(w_key), source(), w_key);
    c.height = CheckedImageSize(Number(h_key), source(), h_key);
    return c;
  }

  Rigid3d Pose(const std::string& r_key, const std::string& t_key) const {
    const Eigen::Matrix3d r = Matrix(r_key, 3, 3);
    const std::vector<double> t = Vector(t_key);
    if (t.size() != 3)
      root_[t_key].Fail("expected a 3-vector, found " + std::to_string(t.size()) + " numbers");
    return Rigid3d::FromMatrix(CheckedRotation(r, source(), r_key),
                               Eigen::Vector3d(t[0], t[1], t[2]));
  }

  const std::string& source() const { return root_.source(); }

 private:
  nlohmann::json tree_;
  JsonField root_;
};

cv::Mat ToMat(const Eigen::MatrixXd& m) {
  cv::Mat out;
  cv::eigen2cv(m, out);
  return out;
}

cv::Mat DistortionMat(const Camera& c) {
  const Eigen::VectorXd d = c.DistortionVector();
  if (d.size() == 0) return cv::Mat::zeros(1, 4, CV_64F);  // pinhole: OpenCV wants 4+
  return ToMat(d.transpose());
}

bool IsIdentity(const Rigid3d& t) {
  return t.rotation.w() == 1.0 && t.rotation.vec().isZero(0) && t.translation.isZero(0);
}

}  // namespace

std::vector<Camera> ParseOpenCvStorage(std::string_view text, std::string_view source) {
  const std::string src(source);
  nlohmann::json tree = ParseOpenCvStorageTree(text, source);
  if (!tree.is_object())
    ThrowInputError(src, "", "expected an OpenCV FileStorage mapping of names to values");
  const StorageReader reader(std::move(tree), src);
  std::vector<Camera> cameras;
  if (reader.Has("camera_matrix")) {
    Camera c = reader.Intrinsics("camera_matrix", "distortion_coefficients", "image_width",
                                 "image_height");
    c.name = reader.String("camera_name").value_or("cam0");
    if (reader.Has("cam_from_world_R") || reader.Has("cam_from_world_T")) {
      c.cam_from_world = reader.Pose("cam_from_world_R", "cam_from_world_T");
    }
    cameras.push_back(c);
  } else if (reader.Has("M1")) {
    Camera c1 = reader.Intrinsics("M1", "D1", "image_width", "image_height");
    const bool own_size = reader.Has("image_width2");
    Camera c2 = reader.Intrinsics("M2", "D2", own_size ? "image_width2" : "image_width",
                                  own_size ? "image_height2" : "image_height");
    const std::vector<std::string> names = reader.Strings("camera_names");
    if (!names.empty() && names.size() != 2) {
      ThrowInputError(src, "camera_names", "expected two names",
                      std::to_string(names.size()) + " names");
    }
    c1.name = names.empty() ? "cam0" : names[0];
    c2.name = names.empty() ? "cam1" : names[1];
    if (reader.Has("cam1_from_world_R") || reader.Has("cam1_from_world_T")) {
      c1.cam_from_world = reader.Pose("cam1_from_world_R", "cam1_from_world_T");
    }
    c2.cam_from_world = reader.Pose("R", "T") * c1.cam_from_world;
    cameras = {c1, c2};
  } else {
    ThrowInputError(src, "camera_matrix",
                    "missing: expected camera_matrix + distortion_coefficients (one camera) or "
                    "M1 D1 M2 D2 R T (stereo pair)");
  }
  for (const Camera& c : cameras) CheckCameraOrThrow(c, src);
  return cameras;
}

std::string SerializeOpenCvStorage(const std::vector<Camera>& cameras, bool xml) {
  D3P_REQUIRE(cameras.size() == 1 || cameras.size() == 2)
      << "the OpenCV layouts hold one or two cameras, got " << cameras.size();
  cv::FileStorage fs(xml ? ".xml" : ".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  const Camera& c1 = cameras[0];
  fs << "image_width" << c1.width << "image_height" << c1.height;
  if (cameras.size() == 1) {
    fs << "camera_name" << c1.name;
    fs << "camera_matrix" << ToMat(c1.K()) << "distortion_coefficients" << DistortionMat(c1);
    if (!IsIdentity(c1.cam_from_world)) {
      fs << "cam_from_world_R" << ToMat(c1.cam_from_world.RotationMatrix());
      fs << "cam_from_world_T" << ToMat(c1.cam_from_world.translation);
    }
  } else {
    const Camera& c2 = cameras[1];
    if (c2.width != c1.width || c2.height != c1.height) {
      fs << "image_width2" << c2.width << "image_height2" << c2.height;
    }
    fs << "camera_names"
       << "[" << c1.name << c2.name << "]";
    fs << "M1" << ToMat(c1.K()) << "D1" << DistortionMat(c1);
    fs << "M2" << ToMat(c2.K()) << "D2" << DistortionMat(c2);
    const Rigid3d cam2_from_cam1 = c2.cam_from_world * c1.cam_from_world.Inverse();
    fs << "R" << ToMat(cam2_from_cam1.RotationMatrix()) << "T" << ToMat(cam2_from_cam1.translation);
    if (!IsIdentity(c1.cam_from_world)) {
      fs << "cam1_from_world_R" << ToMat(c1.cam_from_world.RotationMatrix());
      fs << "cam1_from_world_T" << ToMat(c1.cam_from_world.translation);
    }
  }
  return fs.releaseAndGetString();
}

}  // namespace d3p
