#include "iuv_render/shaded_renderer.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "model_build/makehuman_import.h"
#include "tests/test_support.h"

namespace d3p {
namespace {

Camera FrontCamera(int width, int height) {
  Camera c;
  c.name = "front";
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.9 * width;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  return c;  // at the origin, looking along +z
}

class ShadedRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { context_ = OffscreenContext::Create(64, 64).release(); }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
  }
  static OffscreenContext* context_;
};
OffscreenContext* ShadedRendererTest::context_ = nullptr;

bool IsBackground(const cv::Vec3b& p) { return p == cv::Vec3b(255, 255, 255); }

TEST_F(ShadedRendererTest, ContextIsCoreProfileMesa) {
  EXPECT_FALSE(context_->renderer().empty());
  EXPECT_NE(context_->version().find("Core Profile"), std::string::npos) << context_->version();
}

TEST_F(ShadedRendererTest, CoversExactlyThePixelCentresInsideTheProjectedTriangle) {
  ShadedRenderer renderer(context_);
  const Camera camera = FrontCamera(160, 120);
  const std::vector<Eigen::Vector3d> vertices = {
      {-0.31, -0.2, 2.0}, {0.43, -0.05, 2.5}, {0.05, 0.33, 1.7}};
  const cv::Mat image = renderer.Render(camera, vertices, {{0, 1, 2}});
  Eigen::Vector2d q[3];
  for (int k = 0; k < 3; ++k) q[k] = ProjectWorldPoint(camera, vertices[k]);
  auto edge = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    return ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) /
           (b - a).norm();  // signed distance
  };
  int inside = 0, mismatches = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector2d p(u, v);
      const double d[3] = {edge(q[0], q[1], p), edge(q[1], q[2], p), edge(q[2], q[0], p)};
      const bool all_pos = d[0] > 0 && d[1] > 0 && d[2] > 0,
                 all_neg = d[0] < 0 && d[1] < 0 && d[2] < 0;
      const double margin = std::min({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
      if (margin < 1e-3) continue;  // on an edge: the rasteriser's tie rule decides
      const bool expected = all_pos || all_neg;
      inside += expected;
      mismatches += expected == IsBackground(image.at<cv::Vec3b>(v, u));
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_EQ(mismatches, 0);
}

TEST_F(ShadedRendererTest, NearerSurfacesHideFartherOnes) {
  ShadedRenderer renderer(context_);
  const Camera camera = FrontCamera(64, 64);
  const std::vector<Eigen::Vector3d> vertices = {{-1, -1, 3}, {1, -1, 3}, {0, 1, 3},   // far, red
                                                 {-1, -1, 2}, {1, -1, 2}, {0, 1, 2}};  // near, blue
  const std::vector<Eigen::Vector3f> colors = {{1, 0, 0}, {0, 0, 1}};
  // Draw the near one first, then the far one: depth testing must keep the near one.
  const cv::Mat image =
      renderer.Render(camera, vertices, {{3, 4, 5}, {0, 1, 2}}, {colors[1], colors[0]});
  const cv::Vec3b centre = image.at<cv::Vec3b>(32, 32);  // BGR
  EXPECT_GT(centre[0], 100);
  EXPECT_EQ(centre[2], 0);
}

TEST_F(ShadedRendererTest, RendersTheMakeHumanBody) {
  const auto data = test::DataDir();
  if (!data || !std::filesystem::exists(*data / "makehuman/3dobjs/base.obj"))
    GTEST_SKIP() << "MakeHuman assets absent";
  const ImportedBody body = ImportMakeHumanBody(*data / "makehuman", Skeleton::Default());
  ShadedRenderer renderer(context_);
  // A camera 4 m in front of the body (body faces +x), looking back at it: world z up → image down.
  Camera camera = FrontCamera(240, 320);
  camera.fx = camera.fy = 300;
  camera.cam_from_world = CamFromWorldLookingAt({4, 0, 0.85}, {0, 0, 0.85});
  const cv::Mat image = renderer.Render(camera, body.mesh.rest_vertices, body.triangles);
  // The pelvis and the head top project onto the body; a point beside the hip does not.
  for (const char* joint : {"pelvis", "neck", "left_knee"}) {
    const Eigen::Vector2d p =
        ProjectWorldPoint(camera, body.rest.joint_positions[Skeleton::Default().FindJoint(joint)]);
    EXPECT_FALSE(IsBackground(image.at<cv::Vec3b>(std::lround(p.y()), std::lround(p.x()))))
        << joint;
  }
  EXPECT_TRUE(IsBackground(image.at<cv::Vec3b>(10, 10)));
  test::ScratchDir dir;
  EXPECT_TRUE(cv::imwrite((dir / "front.png").string(), image));
  if (const char* keep = std::getenv("D3P_KEEP_PREVIEW")) cv::imwrite(keep, image);
}

}  // namespace
}  // namespace d3p
