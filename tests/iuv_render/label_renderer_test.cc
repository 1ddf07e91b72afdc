// The label renderer against independent truth: a CPU rasterisation with a
// z-buffer (cv::fillPoly per projected triangle) for the mask, brute-force
// ray–mesh intersection for depth, and the camera model's own projection of
// the labelled surface point for IUV and real lenses.

#include "iuv_render/label_renderer.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "body/body_evaluator.h"
#include "body/model_location.h"
#include "core/camera.h"
#include "core/file_io.h"
#include "core/npy.h"
#include "core/rigid3.h"
#include "iuv_render/label_fields.h"
#include "iuv_render/label_set.h"
#include "simulation/cpu_raster.h"
#include "tests/default_model_for_tests.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

const BodyModel* Model() { return test::DefaultBodyModelForTests(); }

Camera StudioCamera(int size, double azimuth_deg, DistortionModel model = DistortionModel::kNone) {
  Camera c;
  c.name = "cam";
  c.width = c.height = size;
  c.fx = c.fy = 1.6 * size;
  c.cx = (size - 1) / 2.0 + 3.2;
  c.cy = (size - 1) / 2.0 - 2.7;
  const double a = azimuth_deg * 3.14159265358979 / 180;
  c.cam_from_world = CamFromWorldLookingAt(
      Eigen::Vector3d(3.2 * std::cos(a), 3.2 * std::sin(a), 1.2), Eigen::Vector3d(0, 0, 0.95));
  if (model != DistortionModel::kNone) {
    Eigen::VectorXd d(NumDistortionParams(model));
    d.setZero();
    d[0] = -0.18;
    d[1] = 0.05;
    d[2] = 4e-4;
    d[3] = -3e-4;
    c.SetDistortion(d);
  }
  return c;
}

// The left hand in front of the chest, the right knee bent.
BodyParameters TestPose() {
  BodyParameters p;
  p.pose[Skeleton::Default().FindDof("left_elbow_flexion")] = 1.4;
  p.pose[Skeleton::Default().FindDof("left_shoulder_flexion")] = 0.6;
  p.pose[Skeleton::Default().FindDof("right_knee_flexion")] = 0.9;
  return p;
}

class LabelRendererTest : public ::testing::TestWithParam<LabelBackend> {
 protected:
  void SetUp() override {
    model_ = Model();
    if (!model_) GTEST_SKIP() << "shared MakeHuman / ANSUR II data absent";
    BodyEvaluator e(*model_);
    e.Evaluate(TestPose());
    vertices_ = e.vertices();
    context_ = OffscreenContext::Create(64, 64);
    options_.backend = GetParam();
  }
  const BodyModel* model_ = nullptr;
  std::vector<Eigen::Vector3d> vertices_;
  std::unique_ptr<OffscreenContext> context_;
  LabelRenderOptions options_;  // the backend under test
};

TEST_P(LabelRendererTest, MaskMatchesCpuRasterisation) {
  const Camera camera = StudioCamera(512, 20);
  LabelRenderer renderer(context_.get());
  const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
  // CPU: every pixel centre inside a projected triangle, with a z-buffer.
  const simulation::CpuRaster raster =
      simulation::RasterizeOnCpu(camera, vertices_, model_->triangles);
  const cv::Mat cpu = raster.face > 0;
  // Where both see the body, mostly the same face (ties at shared edges aside).
  const double same_face = cv::countNonZero((raster.face == labels.face) & cpu);
  const double inter = cv::countNonZero(cpu & labels.mask),
               uni = cv::countNonZero(cpu | labels.mask);
  EXPECT_GT(inter / uni, 0.995) << "IoU " << inter / uni;
  RecordProperty("iou", std::to_string(inter / uni));
  EXPECT_GT(same_face / inter, 0.99);
  EXPECT_GT(uni, 20000);
}

TEST_P(LabelRendererTest, DepthAndSurfacePointsMatchRayCasting) {
  const Camera camera = StudioCamera(256, -35);
  LabelRenderer renderer(context_.get());
  const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
  std::mt19937 rng(3);
  std::vector<cv::Point> body;
  cv::findNonZero(labels.mask, body);
  ASSERT_GT(body.size(), 1000u);
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  int checked = 0;
  for (int s = 0; s < 60; ++s) {
    const cv::Point px = body[std::uniform_int_distribution<size_t>(0, body.size() - 1)(rng)];
    // Nearest hit of the pixel's ray with every triangle (Möller–Trumbore).
    const UnprojectResult ray = UnprojectPixel(camera, Eigen::Vector2d(px.x, px.y));
    double best = 1e300;
    int best_face = -1;
    for (size_t f = 0; f < model_->triangles.size(); ++f) {
      const auto& t = model_->triangles[f];
      const Eigen::Vector3d e1 = vertices_[t[1]] - vertices_[t[0]],
                            e2 = vertices_[t[2]] - vertices_[t[0]];
      const Eigen::Vector3d h = ray.ray_world.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-15) continue;
      const Eigen::Vector3d q = ray.origin_world - vertices_[t[0]];
      const double u = q.dot(h) / det;
      const Eigen::Vector3d qq = q.cross(e1);
      const double v = ray.ray_world.dot(qq) / det;
      const double d = e2.dot(qq) / det;
      if (u < 0 || v < 0 || u + v > 1 || d <= 0) continue;
      if (d < best) {
        best = d;
        best_face = static_cast<int>(f);
      }
    }
    ASSERT_GE(best_face, 0) << "pixel " << px;
    const double z_true =
        (r * (ray.origin_world + best * ray.ray_world) + camera.cam_from_world.translation).z();
    EXPECT_NEAR(labels.depth.at<float>(px), z_true, 2e-3) << "pixel " << px;
    // The labelled surface point projects back onto its pixel.
    const Eigen::Vector2d back =
        ProjectWorldPoint(camera, LabelSurfacePoint(labels, *model_, vertices_, px.x, px.y));
    EXPECT_LT((back - Eigen::Vector2d(px.x, px.y)).norm(), 0.01);
    ++checked;
  }
  EXPECT_EQ(checked, 60);
}

TEST_P(LabelRendererTest, IuvRoundTripFindsThePixelAgain) {
  // From (chart, u, v) alone: the chart triangle whose UV triangle holds (u, v),
  // its surface point, projected through the camera, lands on the pixel.
  const Camera camera = StudioCamera(256, 180);
  LabelRenderer renderer(context_.get());
  const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
  std::vector<cv::Point> body;
  cv::findNonZero(labels.mask, body);
  ASSERT_GT(body.size(), 5000u);
  std::mt19937 rng(8);
  double worst = 0;
  for (int s = 0; s < 80; ++s) {
    const cv::Point px = body[std::uniform_int_distribution<size_t>(0, body.size() - 1)(rng)];
    const int chart = labels.chart.at<std::uint8_t>(px);
    ASSERT_GE(chart, 1);
    const cv::Vec2f uv = labels.uv.at<cv::Vec2f>(px);
    double best_outside = 1e300;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    for (int t = 0; t < model_->num_triangles(); ++t) {
      if (model_->triangle_charts[t] != chart) continue;
      const auto& c = model_->corner_uvs[t];
      Eigen::Matrix2d m;
      m << c[1].x() - c[0].x(), c[2].x() - c[0].x(), c[1].y() - c[0].y(), c[2].y() - c[0].y();
      if (std::abs(m.determinant()) < 1e-14) continue;
      const Eigen::Vector2d w = m.inverse() * Eigen::Vector2d(uv[0] - c[0].x(), uv[1] - c[0].y());
      const double outside = std::max({0.0, -w.x(), -w.y(), w.x() + w.y() - 1});
      if (outside < best_outside) {
        best_outside = outside;
        const auto& tri = model_->triangles[t];
        point = (1 - w.x() - w.y()) * vertices_[tri[0]] + w.x() * vertices_[tri[1]] +
                w.y() * vertices_[tri[2]];
      }
    }
    EXPECT_LT(best_outside, 1e-4);
    worst =
        std::max(worst, (ProjectWorldPoint(camera, point) - Eigen::Vector2d(px.x, px.y)).norm());
  }
  EXPECT_LE(worst, 0.5);
  // Seen from behind, the torso's back chart dominates its front.
  EXPECT_GT(cv::countNonZero(labels.chart == 1),
            10 * std::max(1, cv::countNonZero(labels.chart == 2)));
}

TEST_P(LabelRendererTest, RealLensLabelsAreWithinHalfAPixel) {
  for (const DistortionModel m : {DistortionModel::kOpenCV5, DistortionModel::kOpenCV8}) {
    const Camera camera = StudioCamera(384, 60, m);
    LabelRenderer renderer(context_.get());
    const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
    std::vector<cv::Point> body;
    cv::findNonZero(labels.mask, body);
    ASSERT_GT(body.size(), 2000u);
    double worst = 0;
    for (size_t i = 0; i < body.size(); i += 17) {
      const cv::Point px = body[i];
      const Eigen::Vector2d back =
          ProjectWorldPoint(camera, LabelSurfacePoint(labels, *model_, vertices_, px.x, px.y));
      worst = std::max(worst, (back - Eigen::Vector2d(px.x, px.y)).norm());
    }
    EXPECT_LE(worst, 0.5) << DistortionModelName(m);
    RecordProperty(std::string("worst_px_") + std::string(DistortionModelName(m)),
                   std::to_string(worst));
  }
}

}  // namespace
}  // namespace d3p

namespace d3p {
namespace {

// The silhouette of a mesh through a camera, independent of d3p's projection:
// corners by cv::projectPoints, then every pixel whose centre lies inside a
// projected triangle.
cv::Mat SilhouetteByOpenCv(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<std::array<int, 3>>& triangles) {
  const Eigen::Vector3d r = camera.cam_from_world.AngleAxis();
  const Eigen::Vector3d& t = camera.cam_from_world.translation;
  const cv::Mat rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat dist(1, std::max(4, NumDistortionParams(camera.model)), CV_64F, cv::Scalar(0));
  for (int i = 0; i < NumDistortionParams(camera.model); ++i)
    dist.at<double>(i) = camera.distortion[i];
  std::vector<cv::Point3d> points;
  for (const Eigen::Vector3d& v : vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(points, rvec, tvec, k, dist, pixels);
  cv::Mat mask(camera.height, camera.width, CV_8U, cv::Scalar(0));
  for (const auto& tri : triangles) {
    const cv::Point2d a = pixels[tri[0]], b = pixels[tri[1]], c = pixels[tri[2]];
    const double area = (b - a).cross(c - a);
    if (area == 0) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x})))),
              x1 = std::min(camera.width - 1,
                            static_cast<int>(std::floor(std::max({a.x, b.x, c.x})))),
              y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y})))),
              y1 = std::min(camera.height - 1,
                            static_cast<int>(std::floor(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const cv::Point2d p(x, y);
        const double wa = (b - p).cross(c - p) / area, wb = (c - p).cross(a - p) / area;
        if (wa >= 0 && wb >= 0 && wa + wb <= 1) mask.at<std::uint8_t>(y, x) = 255;
      }
    }
  }
  return mask;
}

// A studio whose cameras share one lens: one renderer, four poses round the
// body; each view must be that camera's own, against two independent
// silhouettes through the same camera (distortion included): d3p's CPU
// reference rasteriser, and cv::projectPoints with a pixel-centre fill.
TEST_P(LabelRendererTest, ARigOfIdenticalLensesRendersEachCamerasOwnView) {
  for (const DistortionModel m : {DistortionModel::kOpenCV5, DistortionModel::kNone}) {
    LabelRenderer renderer(context_.get());
    std::vector<cv::Mat> masks;
    for (const double azimuth : {0.0, 90.0, 180.0, 270.0}) {
      const Camera camera = StudioCamera(512, azimuth, m);
      const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
      const cv::Mat cpu = simulation::RasterizeOnCpu(camera, vertices_, model_->triangles).face > 0;
      const double inter = cv::countNonZero(cpu & labels.mask),
                   uni = cv::countNonZero(cpu | labels.mask);
      ASSERT_GT(uni, 2000) << DistortionModelName(m) << " at " << azimuth << "°";
      const cv::Mat opencv = SilhouetteByOpenCv(camera, vertices_, model_->triangles);
      const double opencv_iou = static_cast<double>(cv::countNonZero(opencv & labels.mask)) /
                                cv::countNonZero(opencv | labels.mask);
      RecordProperty(std::string("iou_projectpoints_") + std::string(DistortionModelName(m)) + "_" +
                         std::to_string(static_cast<int>(azimuth)),
                     std::to_string(opencv_iou));
      EXPECT_GE(opencv_iou, 0.99) << DistortionModelName(m) << " at " << azimuth
                                  << "°: IoU against cv::projectPoints " << opencv_iou;
      RecordProperty(std::string("iou_") + std::string(DistortionModelName(m)) + "_" +
                         std::to_string(static_cast<int>(azimuth)),
                     std::to_string(inter / uni));
      EXPECT_GE(inter / uni, 0.99)
          << DistortionModelName(m) << " at " << azimuth << "°: IoU " << inter / uni;
      masks.push_back(labels.mask.clone());
    }
    // Front, side and back views differ.
    EXPECT_GT(cv::countNonZero(masks[0] != masks[2]), 500) << DistortionModelName(m);
  }
}

TEST_P(LabelRendererTest, PofHoldsEachLimbsCameraDirection) {
  const Camera camera = StudioCamera(256, 30);
  LabelRenderer renderer(context_.get());
  const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
  BodyEvaluator e(*model_);
  const BodyParameters p = TestPose();
  e.Evaluate(p);
  for (const PofRegion region : {PofRegion::kCharts, PofRegion::kRadius}) {
    PofOptions options;
    options.region = region;
    const cv::Mat index = PofLimbIndex(labels, *model_, vertices_, e.keypoints(), options);
    cv::Mat field;
    PofField(index, camera, e.limb_directions(), &field);
    const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
    std::array<int, kNumLimbs> count{};
    for (int y = 0; y < field.rows; ++y) {
      for (int x = 0; x < field.cols; ++x) {
        const int l = index.at<std::int8_t>(y, x);
        const float* v = field.ptr<float>(y) + 3 * kNumLimbs * x;
        for (int m = 0; m < kNumLimbs; ++m) {
          const Eigen::Vector3d got(v[3 * m], v[3 * m + 1], v[3 * m + 2]);
          if (m != l) {
            ASSERT_EQ(got.norm(), 0.0);
            continue;
          }
          ASSERT_NEAR(got.norm(), 1.0, 1e-6);
          ASSERT_LT((got - r * e.limb_directions()[l]).norm(), 1e-6);
          ++count[l];
        }
        if (region == PofRegion::kCharts && l < 0 && labels.face.at<int>(y, x)) {
          const int c = labels.chart.at<std::uint8_t>(y, x);
          ASSERT_TRUE(c >= 3 && c <= 6) << "only hands and feet carry no limb, chart " << c;
        }
      }
    }
    // The bent left forearm and the right shin are in view with their own limbs.
    EXPECT_GT(count[5], 100);
    EXPECT_GT(count[8], 100);
  }
}

TEST_P(LabelRendererTest, HeatmapPeaksSitOnTheProjectedKeypoints) {
  const Camera camera = StudioCamera(320, -20, DistortionModel::kOpenCV5);
  LabelRenderer renderer(context_.get());
  const LabelImages labels = renderer.Render(camera, *model_, vertices_, options_);
  BodyEvaluator e(*model_);
  const BodyParameters p = TestPose();
  e.EvaluateKeypoints(p);
  const KeypointLabels kp = LabelKeypoints(camera, labels, *model_, e.keypoints());
  cv::Mat maps;
  KeypointHeatmaps(kp, camera.width, camera.height, 2.5, &maps);
  std::vector<cv::Mat> channels;
  cv::split(maps, channels);
  for (int k = 0; k < kNumKeypoints; ++k) {
    ASSERT_TRUE(kp.in_image[k]) << KeypointNames()[k];
    // Independent of the heatmap code: the camera model's projection.
    const Eigen::Vector2d truth = ProjectWorldPoint(camera, e.keypoints()[k]);
    cv::Point peak;
    cv::minMaxLoc(channels[k], nullptr, nullptr, nullptr, &peak);
    EXPECT_LE(std::abs(peak.x - truth.x()), 0.5 + 1e-9) << KeypointNames()[k];
    EXPECT_LE(std::abs(peak.y - truth.y()), 0.5 + 1e-9) << KeypointNames()[k];
    // Sub-pixel: the weighted centroid within ±4σ of the peak.
    double sw = 0, sx = 0, sy = 0;
    for (int y = peak.y - 10; y <= peak.y + 10; ++y) {
      for (int x = peak.x - 10; x <= peak.x + 10; ++x) {
        const double w = channels[k].at<float>(y, x);
        sw += w;
        sx += w * x;
        sy += w * y;
      }
    }
    EXPECT_LT((Eigen::Vector2d(sx / sw, sy / sw) - truth).norm(), 0.05) << KeypointNames()[k];
  }
}

TEST_P(LabelRendererTest, AWristBehindTheBodyIsOccluded) {
  // At rest, seen from the subject's right, the left wrist hangs behind the
  // hips; from the left it is in plain view. The nose hides from behind.
  BodyEvaluator e(*model_);
  e.Evaluate({});
  LabelRenderer renderer(context_.get());
  const int left_wrist = 7, right_wrist = 4, nose = 0;
  auto labels_from = [&](double azimuth) {
    const Camera c = StudioCamera(256, azimuth);
    return LabelKeypoints(c, renderer.Render(c, *model_, e.vertices(), options_), *model_,
                          e.keypoints());
  };
  const KeypointLabels right_side = labels_from(-90), left_side = labels_from(90),
                       front = labels_from(0), back = labels_from(180);
  EXPECT_TRUE(right_side.in_image[left_wrist]);
  EXPECT_FALSE(right_side.visible[left_wrist]);
  EXPECT_TRUE(right_side.visible[right_wrist]);
  EXPECT_TRUE(left_side.visible[left_wrist]);
  EXPECT_FALSE(left_side.visible[right_wrist]);
  EXPECT_TRUE(front.visible[nose]);
  EXPECT_FALSE(back.visible[nose]);
}

TEST_P(LabelRendererTest, MirroredPoseAndCameraGiveTheFlippedIuv) {
  const Skeleton& s = Skeleton::Default();
  BodyParameters p = TestPose();
  p.pose[s.FindDof("spine_upper_twist_left")] = 0.3;
  p.pose[3] = 0.1;
  p.pose[5] = 0.4;
  BodyParameters q = p;
  q.pose = s.MirrorPose(p.pose);
  BodyEvaluator e(*model_), f(*model_);
  e.Evaluate(p);
  f.Evaluate(q);
  const Camera camera = StudioCamera(256, 35);
  // The mirrored camera: world mirrored in y = 0, image flipped left-right.
  Camera mirrored = camera;
  const Eigen::Matrix3d flip_x = Eigen::Vector3d(-1, 1, 1).asDiagonal(),
                        mirror_y = Eigen::Vector3d(1, -1, 1).asDiagonal();
  mirrored.cam_from_world =
      Rigid3d::FromMatrix(flip_x * camera.cam_from_world.RotationMatrix() * mirror_y,
                          flip_x * camera.cam_from_world.translation);
  mirrored.cx = camera.width - 1 - camera.cx;
  LabelRenderer renderer(context_.get());
  const LabelImages a = renderer.Render(camera, *model_, e.vertices(), options_);
  const LabelImages b = renderer.Render(mirrored, *model_, f.vertices(), options_);
  int body = 0, same_chart = 0, uv_close = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int ca = a.chart.at<std::uint8_t>(y, x),
                cb = b.chart.at<std::uint8_t>(y, camera.width - 1 - x);
      if (!ca && !cb) continue;
      ++body;
      if (FlippedChart(ca) != cb) continue;
      ++same_chart;
      cv::Vec2f ua = a.uv.at<cv::Vec2f>(y, x), ub = b.uv.at<cv::Vec2f>(y, camera.width - 1 - x);
      if (ca == 1 || ca == 2) ub[1] = 1 - ub[1];  // the torso charts are symmetric in v
      if (std::abs(ua[0] - ub[0]) < 1e-3 && std::abs(ua[1] - ub[1]) < 1e-3) ++uv_close;
    }
  }
  EXPECT_GT(body, 5000);
  EXPECT_GT(static_cast<double>(same_chart) / body, 0.995);
  EXPECT_GT(static_cast<double>(uv_close) / same_chart, 0.99);
}

}  // namespace
}  // namespace d3p

namespace d3p {
namespace {

TEST_P(LabelRendererTest, AtlasTextureFollowsTheDensePoseLayout) {
  // Each tile: blue = its chart, red = the column inside the tile, green = the row.
  cv::Mat atlas(800, 1200, CV_8UC3);
  for (int y = 0; y < atlas.rows; ++y) {
    for (int x = 0; x < atlas.cols; ++x)
      atlas.at<cv::Vec3b>(y, x) = cv::Vec3b(1 + (y / 200) * 6 + x / 200, y % 200, x % 200);
  }
  BodyEvaluator e(*model_);
  e.Evaluate(TestPose());
  LabelRenderer renderer(context_.get());
  const Camera camera = StudioCamera(200, 120);
  LabelSetOptions options;
  options.kinds = kLabelRgb;
  options.shading.atlas = atlas;
  options.shading.ambient = 1;  // no shading: the texel itself
  options.render = options_;
  LabelSet set;
  ComputeLabelSet(&renderer, camera, *model_, e, options, &set);
  int body = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int chart = set.images.chart.at<std::uint8_t>(y, x);
      if (!chart) continue;
      ++body;
      const cv::Vec3b c = set.rgb.at<cv::Vec3b>(y, x);
      const cv::Vec2f uv = set.images.uv.at<cv::Vec2f>(y, x);
      ASSERT_EQ(c[0], chart);
      ASSERT_EQ(c[2], std::lround(uv[0] * 199));
      ASSERT_EQ(c[1], std::lround((1 - uv[1]) * 199));
    }
  }
  EXPECT_GT(body, 1000);
}

TEST_P(LabelRendererTest, WrittenPofAndHeatmapsAreTheDenseFields) {
  // The writer streams POF and heatmaps row by row from the compact set; the
  // files must hold exactly the dense fields in float16.
  BodyEvaluator e(*model_);
  e.Evaluate(TestPose());
  LabelRenderer renderer(context_.get());
  const Camera camera = StudioCamera(160, 10);
  LabelSetOptions options;
  options.kinds = kLabelPof | kLabelPofLimbs | kLabelHeatmaps;
  options.render = options_;
  LabelSet set;
  ComputeLabelSet(&renderer, camera, *model_, e, options, &set);
  test::ScratchDir dir;
  WriteLabelSet(dir.path(), "f", set, camera, TestPose(), "f", options);
  cv::Mat pof, maps, pof_half, maps_half;
  PofField(set.pof_limb, camera, e.limb_directions(), &pof);
  KeypointHeatmaps(set.keypoints, camera.width, camera.height, options.heatmap_sigma_px, &maps);
  pof.convertTo(pof_half, CV_16F);
  maps.convertTo(maps_half, CV_16F);
  EXPECT_EQ(ReadTextFile(dir / "f_pof.npy"), NpyBytes(pof_half));
  EXPECT_EQ(ReadTextFile(dir / "f_heatmaps.npy"), NpyBytes(maps_half));
  EXPECT_GT(cv::countNonZero(set.pof_limb >= 0), 1000);
  // The compact form: limb + 1 per pixel, and the directions in labels.json.
  const cv::Mat limbs = cv::imread((dir / "f_poflimbs.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(limbs.type(), CV_8U);
  cv::Mat expected;
  set.pof_limb.convertTo(expected, CV_8U, 1, 1);
  EXPECT_EQ(cv::countNonZero(limbs != expected), 0);
  const auto record = nlohmann::json::parse(ReadTextFile(dir / "f_labels.json"));
  const Eigen::Matrix3d r = camera.cam_from_world.RotationMatrix();
  for (int l = 0; l < kNumLimbs; ++l) {
    const Eigen::Vector3d d(record["limb_directions_camera"][l][0],
                            record["limb_directions_camera"][l][1],
                            record["limb_directions_camera"][l][2]);
    EXPECT_LT((d - r * e.limb_directions()[l]).norm(), 1e-6);
  }
}

TEST_P(LabelRendererTest, BackendsAgree) {
  // Not independent truth (that is above, for each backend): the CPU raster and
  // OSMesa label the same pixels with the same faces and weights.
  const Camera camera = StudioCamera(384, 75);
  LabelRenderer renderer(context_.get());
  LabelRenderOptions other = options_;
  other.backend =
      options_.backend == LabelBackend::kCpu ? LabelBackend::kOsMesa : LabelBackend::kCpu;
  const LabelImages a = renderer.Render(camera, *model_, vertices_, options_),
                    b = renderer.Render(camera, *model_, vertices_, other);
  const cv::Mat both = a.mask & b.mask, either = a.mask | b.mask;
  EXPECT_GT(static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either), 0.998);
  const double same_face = cv::countNonZero((a.face == b.face) & both);
  EXPECT_GT(same_face / cv::countNonZero(both), 0.995);
  double worst_weight = 0, worst_depth = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (!a.face.at<int>(y, x) || a.face.at<int>(y, x) != b.face.at<int>(y, x)) continue;
      worst_weight = std::max(worst_weight, cv::norm(a.barycentric.at<cv::Vec3f>(y, x) -
                                                         b.barycentric.at<cv::Vec3f>(y, x),
                                                     cv::NORM_INF));
      worst_depth = std::max(worst_depth,
                             double(std::abs(a.depth.at<float>(y, x) - b.depth.at<float>(y, x))));
    }
  }
  EXPECT_LT(worst_weight, 1e-3);
  EXPECT_LT(worst_depth, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Backends, LabelRendererTest,
                         ::testing::Values(LabelBackend::kCpu, LabelBackend::kOsMesa),
                         [](const ::testing::TestParamInfo<LabelBackend>& info) {
                           return std::string(info.param == LabelBackend::kCpu ? "Cpu" : "OsMesa");
                         });

}  // namespace
}  // namespace d3p
