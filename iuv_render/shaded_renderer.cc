#include "iuv_render/shaded_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <opencv2/imgproc.hpp>

#include "body/mesh_topology.h"
#include "core/error.h"
#include "iuv_render/gl_program.h"

namespace d3p {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position_world;
layout(location = 1) in vec3 color;
layout(location = 2) in vec3 normal_world;
uniform mat4 cam_from_world;
uniform mat4 projection;
out vec3 position_cam;
out vec3 vertex_color;
out vec3 normal_cam;
void main() {
  vec4 p = cam_from_world * vec4(position_world, 1.0);
  position_cam = p.xyz;
  vertex_color = color;
  normal_cam = mat3(cam_from_world) * normal_world;
  gl_Position = projection * p;
}
)";

// Smooth shading from interpolated vertex normals, or flat shading from
// screen-space derivatives (faceted; the normal attribute is then zero).
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 position_cam;
in vec3 vertex_color;
in vec3 normal_cam;
uniform float ambient;
uniform int smooth_shading;
out vec4 fragment;
void main() {
  vec3 n = smooth_shading != 0 ? normalize(normal_cam) : normalize(cross(dFdx(position_cam), dFdy(position_cam)));
  float lambert = abs(dot(n, normalize(-position_cam)));
  fragment = vec4(vertex_color * (ambient + (1.0 - ambient) * lambert), 1.0);
}
)";

}  // namespace

bool ShadedRenderOptions::Check(std::string* why) const {
  auto in_unit = [](const Eigen::Vector3f& c) {
    return (c.array() >= 0).all() && (c.array() <= 1).all();
  };
  if (!in_unit(color) || !in_unit(background)) {
    if (why) *why = "colours must lie in [0, 1]";
    return false;
  }
  if (!(ambient >= 0 && ambient <= 1)) {
    if (why) *why = "ambient must lie in [0, 1]";
    return false;
  }
  if (!(near_m > 0 && far_m > near_m)) {
    if (why) *why = "need 0 < near_m < far_m";
    return false;
  }
  return true;
}

Eigen::Matrix4f GlProjection(const Camera& camera, double near_m, double far_m) {
  const double w = camera.width, h = camera.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2 * camera.fx / w;
  p(0, 2) = 2 * (camera.cx + 0.5) / w - 1;
  p(1, 1) = -2 * camera.fy / h;
  p(1, 2) = 1 - 2 * (camera.cy + 0.5) / h;
  p(2, 2) = (far_m + near_m) / (far_m - near_m);
  p(2, 3) = -2 * far_m * near_m / (far_m - near_m);
  p(3, 2) = 1;
  return p.cast<float>();
}

void SetCameraUniforms(unsigned program, const Camera& camera, double near_m, double far_m) {
  Eigen::Matrix4f cam_from_world = Eigen::Matrix4f::Identity();
  cam_from_world.topLeftCorner<3, 3>() = camera.cam_from_world.RotationMatrix().cast<float>();
  cam_from_world.topRightCorner<3, 1>() = camera.cam_from_world.translation.cast<float>();
  const Eigen::Matrix4f projection = GlProjection(camera, near_m, far_m);
  glUniformMatrix4fv(glGetUniformLocation(program, "cam_from_world"), 1, GL_FALSE,
                     cam_from_world.data());
  glUniformMatrix4fv(glGetUniformLocation(program, "projection"), 1, GL_FALSE, projection.data());
}

ShadedRenderer::ShadedRenderer(OffscreenContext* context) : context_(context) {
  D3P_REQUIRE(context_ != nullptr) << "shaded renderer needs a context";
  context_->MakeCurrent(context_->width(), context_->height());
  program_ = LinkShaderProgram(kVertexShader, kFragmentShader, "shaded renderer");
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float),
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 9 * sizeof(float),
                        reinterpret_cast<void*>(6 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glEnableVertexAttribArray(2);
}

ShadedRenderer::~ShadedRenderer() {
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (program_) glDeleteProgram(program_);
}

cv::Mat ShadedRenderer::Render(const Camera& camera, const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<std::array<int, 3>>& triangles,
                               const std::vector<Eigen::Vector3f>& triangle_colors,
                               const ShadedRenderOptions& options) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  D3P_REQUIRE(triangle_colors.empty() || triangle_colors.size() == triangles.size())
      << triangle_colors.size() << " colours for " << triangles.size() << " triangles";
  CheckCameraOrThrow(camera, "shaded renderer");
  context_->MakeCurrent(camera.width, camera.height);
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[t][k];
      D3P_REQUIRE(v >= 0 && v < static_cast<int>(vertices.size()))
          << "triangle " << t << " names vertex " << v;
    }
  }
  // Area-weighted vertex normals (for smooth shading).
  normals_.assign(vertices.size(), Eigen::Vector3f::Zero());
  if (options.smooth) {
    const std::vector<Eigen::Vector3d> normals = VertexNormals(vertices, triangles);
    for (size_t v = 0; v < normals.size(); ++v) normals_[v] = normals[v].cast<float>();
  }
  interleaved_.clear();
  interleaved_.reserve(triangles.size() * 27);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3f color = triangle_colors.empty() ? options.color : triangle_colors[t];
    for (int k = 0; k < 3; ++k) {
      const int v = triangles[t][k];
      const Eigen::Vector3f p = vertices[v].cast<float>();
      const Eigen::Vector3f& n = normals_[v];
      interleaved_.insert(interleaved_.end(), {p.x(), p.y(), p.z(), color.x(), color.y(), color.z(),
                                               n.x(), n.y(), n.z()});
    }
  }
  glViewport(0, 0, camera.width, camera.height);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glClearColor(options.background.x(), options.background.y(), options.background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program_);
  SetCameraUniforms(program_, camera, options.near_m, options.far_m);
  glUniform1f(glGetUniformLocation(program_, "ambient"), options.ambient);
  glUniform1i(glGetUniformLocation(program_, "smooth_shading"), options.smooth ? 1 : 0);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved_.size() * sizeof(float)),
               interleaved_.data(), GL_STREAM_DRAW);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(triangles.size() * 3));
  cv::Mat rgba(camera.height, camera.width, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, camera.width, camera.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) throw Error("shaded renderer: OpenGL error " + std::to_string(error));
  cv::Mat flipped, bgr;
  cv::flip(rgba, flipped, 0);  // OpenGL's first row is the bottom one
  cv::cvtColor(flipped, bgr, cv::COLOR_RGBA2BGR);
  return bgr;
}

}  // namespace d3p
