// OpenCV FileStorage (YAML or XML). Two layouts:
//  - one camera: camera_matrix, distortion_coefficients, image_width, image_height
//    (+ d3p's optional camera_name, cam_from_world_R, cam_from_world_T);
//  - a stereo pair as written by OpenCV's stereo_calib: M1 D1 M2 D2 R T, where
//    (R, T) maps camera-1 points into camera 2 (+ image_width/height, and d3p's
//    optional camera_names, cam1_from_world_R/T, image_width2/height2).

#include "core/camera_formats.h"  // Eigen first: opencv2/core/eigen.hpp needs it

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"

namespace d3p {
namespace {

class StorageReader {
 public:
  StorageReader(const cv::FileStorage& fs, std::string source) : fs_(fs), source_(std::move(source)) {}

  bool Has(const std::string& key) const { return !fs_[key].empty(); }

  cv::Mat Matrix(const std::string& key, int rows, int cols) const {
    const cv::FileNode node = fs_[key];
    if (node.empty()) ThrowInputError(source_, key, "missing required field");
    cv::Mat m;
    try {
      node >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
    if (m.empty() || m.channels() != 1) {
      ThrowInputError(source_, key, "expected an opencv-matrix of numbers");
    }
    if (rows > 0 && (m.rows != rows || m.cols != cols)) {
      ThrowInputError(source_, key,
                      "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix",
                      std::to_string(m.rows) + "x" + std::to_string(m.cols));
    }
    cv::Mat d;
    m.convertTo(d, CV_64F);
    for (int i = 0; i < d.rows; ++i) {
      for (int j = 0; j < d.cols; ++j) {
        if (!std::isfinite(d.at<double>(i, j))) {
          ThrowInputError(source_, key + "[" + std::to_string(i) + "," + std::to_string(j) + "]",
                          "must be finite", FormatDouble(d.at<double>(i, j)));
        }
      }
    }
    return d;
  }

  std::vector<double> Vector(const std::string& key) const {
    cv::Mat m = Matrix(key, 0, 0);
    if (m.rows != 1 && m.cols != 1) {
      ThrowInputError(source_, key, "expected a row or column vector",
                      std::to_string(m.rows) + "x" + std::to_string(m.cols));
    }
    return std::vector<double>(m.begin<double>(), m.end<double>());
  }

  double Number(const std::string& key) const {
    const cv::FileNode node = fs_[key];
    if (node.empty()) ThrowInputError(source_, key, "missing required field");
    if (!node.isReal() && !node.isInt()) ThrowInputError(source_, key, "expected a number");
    return node.real();
  }

  std::optional<std::string> String(const std::string& key) const {
    const cv::FileNode node = fs_[key];
    if (node.empty()) return std::nullopt;
    if (!node.isString()) ThrowInputError(source_, key, "expected a string");
    return node.string();
  }

  std::vector<std::string> Strings(const std::string& key) const {
    std::vector<std::string> out;
    const cv::FileNode node = fs_[key];
    if (node.empty()) return out;
    if (!node.isSeq()) ThrowInputError(source_, key, "expected a sequence of names");
    for (const cv::FileNode& item : node) {
      if (!item.isString()) ThrowInputError(source_, key, "expected a sequence of names");
      out.push_back(item.string());
    }
    return out;
  }

  Camera Intrinsics(const std::string& k_key, const std::string& d_key, const std::string& w_key,
                    const std::string& h_key) const {
    Camera c;
    Eigen::Matrix3d k;
    cv::cv2eigen(Matrix(k_key, 3, 3), k);
    SetFromCameraMatrix(k, source_, k_key, &c);
    SetDistortionChecked(Vector(d_key), source_, d_key, &c);
    c.width = CheckedImageSize(Number(w_key), source_, w_key);
    c.height = CheckedImageSize(Number(h_key), source_, h_key);
    return c;
  }

  Rigid3d Pose(const std::string& r_key, const std::string& t_key) const {
    Eigen::Matrix3d r;
    cv::cv2eigen(Matrix(r_key, 3, 3), r);
    const cv::Mat t = Matrix(t_key, 0, 0);
    if (t.total() != 3) {
      ThrowInputError(source_, t_key, "expected a 3-vector",
                      std::to_string(t.rows) + "x" + std::to_string(t.cols));
    }
    return Rigid3d::FromMatrix(CheckedRotation(r, source_, r_key),
                               Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
  }

 private:
  const cv::FileStorage& fs_;
  std::string source_;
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
  cv::FileStorage fs;
  try {
    // FileStorage needs a header to detect the format from memory.
    fs.open(std::string(text), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    ThrowInputError(src, "", "not a readable OpenCV FileStorage file: " + std::string(e.err));
  }
  if (!fs.isOpened()) ThrowInputError(src, "", "not a readable OpenCV FileStorage file");
  const StorageReader reader(fs, src);
  std::vector<Camera> cameras;
  if (reader.Has("camera_matrix")) {
    Camera c = reader.Intrinsics("camera_matrix", "distortion_coefficients", "image_width", "image_height");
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
  D3P_CHECK(cameras.size() == 1 || cameras.size() == 2)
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
    fs << "camera_names" << "[" << c1.name << c2.name << "]";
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
