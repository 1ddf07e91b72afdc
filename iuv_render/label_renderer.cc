#include "iuv_render/label_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "iuv_render/gl_program.h"
#include "iuv_render/shaded_renderer.h"  // SetCameraUniforms

namespace d3p {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec4 position_world;
uniform mat4 cam_from_world;
uniform mat4 projection;
void main() {
  gl_Position = projection * (cam_from_world * vec4(position_world.xyz, 1.0));
}
)";

// Indexed drawing shades each vertex once; the fragment finds its face from
// gl_PrimitiveID (triangles are drawn in model order), fetches the corners
// and intersects its own pixel's ray with the face (Möller–Trumbore in camera
// coordinates): exact, perspective-correct weights and depth, and nothing is
// interpolated across vertices.
constexpr const char* kFragmentShader = R"(#version 330 core
uniform samplerBuffer positions;  // world xyz(w) per vertex
uniform isamplerBuffer corners;   // three vertex indices per face
uniform mat4 cam_from_world;
uniform vec4 intrinsics;          // fx, fy, cx, cy
uniform float image_height;
layout(location = 0) out int face;
layout(location = 1) out float depth;
layout(location = 2) out vec2 weights;
vec3 Corner(int k) {
  int v = texelFetch(corners, 3 * gl_PrimitiveID + k).r;
  return (cam_from_world * vec4(texelFetch(positions, v).xyz, 1.0)).xyz;
}
void main() {
  vec3 p0 = Corner(0), p1 = Corner(1), p2 = Corner(2);
  // d3p pixel centres are integers with y down; window coordinates are +0.5 with y up.
  vec2 pixel = vec2(gl_FragCoord.x - 0.5, image_height - gl_FragCoord.y - 0.5);
  vec3 d = vec3((pixel.x - intrinsics.z) / intrinsics.x, (pixel.y - intrinsics.w) / intrinsics.y, 1.0);
  vec3 e1 = p1 - p0, e2 = p2 - p0;
  vec3 h = cross(d, e2);
  float inv = 1.0 / dot(e1, h);
  vec3 s = -p0;
  float u = dot(s, h) * inv;
  vec3 q = cross(s, e1);
  float v = dot(d, q) * inv;
  face = gl_PrimitiveID + 1;
  depth = dot(e2, q) * inv;  // the ray's z is 1, so its parameter is camera z
  weights = vec2(1.0 - u - v, u);  // the third weight is v
}
)";

}  // namespace

bool LabelRenderOptions::Check(std::string* why) const {
  if (!(near_m > 0 && far_m > near_m)) {
    if (why) *why = "need 0 < near_m < far_m";
    return false;
  }
  if (oversample < 1 || oversample > 8) {
    if (why) *why = "oversample must be 1..8";
    return false;
  }
  return true;
}

// The framebuffer: face (R32I), camera depth (R32F), two barycentric weights (RG32F), depth buffer.
struct LabelRenderer::Targets {
  GLuint fbo = 0;
  GLuint color[3] = {0, 0, 0};
  GLuint depth = 0;
  int width = 0, height = 0;

  void Resize(int w, int h) {
    if (w == width && h == height) return;
    Release();
    width = w;
    height = h;
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(3, color);
    const GLenum formats[3] = {GL_R32I, GL_R32F, GL_RG32F};
    for (int i = 0; i < 3; ++i) {
      glBindRenderbuffer(GL_RENDERBUFFER, color[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER,
                                color[i]);
    }
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw Error("label renderer: framebuffer " + std::to_string(w) + "x" + std::to_string(h) +
                  " is incomplete (status " + std::to_string(status) + ")");
    }
  }
  void Release() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (color[0]) glDeleteRenderbuffers(3, color);
    if (depth) glDeleteRenderbuffers(1, &depth);
    fbo = depth = 0;
    color[0] = color[1] = color[2] = 0;
    width = height = 0;
  }
};

// For a distorted camera: the pinhole camera rendered instead, and for each
// output pixel the index of the pinhole pixel on its ray (−1: none).
struct LabelRenderer::Remap {
  Camera pinhole;
  std::vector<int> source;
};

LabelRenderer::LabelRenderer(OffscreenContext* context)
    : context_(context), targets_(std::make_unique<Targets>()) {
  if (!context_) return;  // CPU backend only
  context_->MakeCurrent(context_->width(), context_->height());
  program_ = LinkShaderProgram(kVertexShader, kFragmentShader, "label renderer");
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glGenTextures(2, textures_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  // The same buffers, read by the fragment shader as buffer textures.
  glBindTexture(GL_TEXTURE_BUFFER, textures_[0]);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, vbo_);
  glBindTexture(GL_TEXTURE_BUFFER, textures_[1]);
  glTexBuffer(GL_TEXTURE_BUFFER, GL_R32I, ibo_);
}

LabelRenderer::~LabelRenderer() {
  if (!context_) return;
  targets_->Release();
  glDeleteTextures(2, textures_);
  if (ibo_) glDeleteBuffers(1, &ibo_);
  if (vbo_) glDeleteBuffers(1, &vbo_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  if (program_) glDeleteProgram(program_);
}

void LabelRenderer::DrawWithOpenGl(const Camera& camera, const BodyModel& model,
                                   const std::vector<Eigen::Vector3d>& vertices,
                                   const LabelRenderOptions& options) {
  if (!context_) throw Error("label renderer: the osmesa backend needs an OpenGL context");
  context_->MakeCurrent(context_->width(), context_->height());
  targets_->Resize(camera.width, camera.height);
  positions_.resize(4 * vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    positions_[4 * i] = static_cast<float>(vertices[i].x());
    positions_[4 * i + 1] = static_cast<float>(vertices[i].y());
    positions_[4 * i + 2] = static_cast<float>(vertices[i].z());
    positions_[4 * i + 3] = 1.0f;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, targets_->fbo);
  const GLenum buffers[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
  glDrawBuffers(3, buffers);
  glViewport(0, 0, camera.width, camera.height);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  // A closed, consistently oriented mesh seen from outside shows only front
  // faces; culling the back ones halves llvmpipe's per-triangle setup, its main
  // cost. (The projection flips both y and the depth sense, so the winding seen by GL is the
  // model's own.)
  if (options.cull_back_faces) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
  } else {
    glDisable(GL_CULL_FACE);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  const GLint zero_int[4] = {0, 0, 0, 0};
  const GLfloat zero_float[4] = {0, 0, 0, 0};
  const GLfloat far_depth = 1.0f;
  glClearBufferiv(GL_COLOR, 0, zero_int);
  glClearBufferfv(GL_COLOR, 1, zero_float);
  glClearBufferfv(GL_COLOR, 2, zero_float);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);
  glUseProgram(program_);
  SetCameraUniforms(program_, camera, options.near_m, options.far_m);
  glUniform4f(glGetUniformLocation(program_, "intrinsics"), static_cast<float>(camera.fx),
              static_cast<float>(camera.fy), static_cast<float>(camera.cx),
              static_cast<float>(camera.cy));
  glUniform1f(glGetUniformLocation(program_, "image_height"), static_cast<float>(camera.height));
  glUniform1i(glGetUniformLocation(program_, "positions"), 0);
  glUniform1i(glGetUniformLocation(program_, "corners"), 1);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions_.size() * sizeof(float)),
               positions_.data(), GL_STREAM_DRAW);
  if (indexed_triangles_ != model.triangles) {
    // The model's triangles change rarely: upload them once per model (comparing costs far
    // less than the upload).
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * model.triangles.size());
    for (const auto& t : model.triangles)
      indices.insert(indices.end(),
                     {std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)), indices.data(),
                 GL_STATIC_DRAW);
    indexed_triangles_ = model.triangles;
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_BUFFER, textures_[0]);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_BUFFER, textures_[1]);
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * model.triangles.size()), GL_UNSIGNED_INT,
                 nullptr);
  glActiveTexture(GL_TEXTURE0);
  // Read back; OpenGL's first row is the bottom one.
  const int w = camera.width, h = camera.height;
  face_.create(h, w, CV_32S);
  depth_.create(h, w, CV_32F);
  weights_.create(h, w, CV_32FC2);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_INT, face_.data);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, depth_.data);
  glReadBuffer(GL_COLOR_ATTACHMENT2);
  glReadPixels(0, 0, w, h, GL_RG, GL_FLOAT, weights_.data);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) throw Error("label renderer: OpenGL error " + std::to_string(error));
}

namespace {

void CreateLabelImages(int w, int h, LabelImages* out) {
  out->face.create(h, w, CV_32S);
  out->uv.create(h, w, CV_32FC2);
  out->depth.create(h, w, CV_32F);
  out->barycentric.create(h, w, CV_32FC3);
  out->chart.create(h, w, CV_8U);
  out->mask.create(h, w, CV_8U);
}

}  // namespace

void LabelRenderer::Rasterize(const Camera& camera, const BodyModel& model,
                              const std::vector<Eigen::Vector3d>& vertices,
                              const LabelRenderOptions& options) {
  D3P_REQUIRE(static_cast<int>(vertices.size()) == model.num_vertices())
      << vertices.size() << " vertices for a model of " << model.num_vertices();
  // OpenGL's first row is the bottom one; the CPU raster's the top one.
  raster_bottom_up_ = options.backend == LabelBackend::kOsMesa;
  if (raster_bottom_up_) {
    DrawWithOpenGl(camera, model, vertices, options);
  } else {
    cpu_raster_.Rasterize(camera, vertices, model.triangles, options.near_m, options.far_m,
                          options.cull_back_faces, &face_, &depth_, &weights_);
  }
}

void LabelRenderer::DeriveLabels(const BodyModel& model, const std::vector<int>* source, int w,
                                 int h, LabelImages* labels) const {
  CreateLabelImages(w, h, labels);
  LabelImages& out = *labels;
  const int raster_w = face_.cols, raster_h = face_.rows;
  const int* face_in = face_.ptr<int>();
  const float* depth_in = depth_.ptr<float>();
  const cv::Vec2f* weights_in = weights_.ptr<cv::Vec2f>();
  for (int y = 0; y < h; ++y) {
    int* face_out = out.face.ptr<int>(y);
    cv::Vec2f* uv_out = out.uv.ptr<cv::Vec2f>(y);
    float* depth_out = out.depth.ptr<float>(y);
    cv::Vec3f* bary_out = out.barycentric.ptr<cv::Vec3f>(y);
    std::uint8_t* chart_out = out.chart.ptr<std::uint8_t>(y);
    std::uint8_t* mask_out = out.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      // The raster pixel this output pixel takes its label from (top row first).
      int s = source ? (*source)[static_cast<size_t>(y) * w + x] : y * w + x;
      if (s >= 0 && raster_bottom_up_) s = (raster_h - 1 - s / raster_w) * raster_w + s % raster_w;
      const int f = s >= 0 ? face_in[s] : 0;
      face_out[x] = f;
      if (!f) {
        uv_out[x] = cv::Vec2f(0, 0);
        depth_out[x] = 0;
        bary_out[x] = cv::Vec3f(0, 0, 0);
        chart_out[x] = mask_out[x] = 0;
        continue;
      }
      const float b0 = weights_in[s][0], b1 = weights_in[s][1];
      const cv::Vec3f b(b0, b1, 1 - b0 - b1);
      const auto& c = model.corner_uvs[f - 1];
      uv_out[x] = cv::Vec2f(b[0] * c[0].x() + b[1] * c[1].x() + b[2] * c[2].x(),
                            b[0] * c[0].y() + b[1] * c[1].y() + b[2] * c[2].y());
      depth_out[x] = depth_in[s];
      bary_out[x] = b;
      chart_out[x] = model.triangle_charts[f - 1];
      mask_out[x] = 255;
    }
  }
}

const LabelRenderer::Remap& LabelRenderer::RemapFor(const Camera& camera,
                                                    const LabelRenderOptions& options) {
  char key[512];
  std::snprintf(key, sizeof(key), "%d %d %.17g %.17g %.17g %.17g %d", camera.width, camera.height,
                camera.fx, camera.fy, camera.cx, camera.cy, options.oversample);
  std::string k = key;
  for (double d :
       camera
           .distortion) {  // full precision: cameras differing in the 7th digit need their own map
    std::snprintf(key, sizeof(key), " %.17g", d);
    k += key;
  }
  k += " " + std::to_string(static_cast<int>(camera.model));
  auto it = remaps_.find(k);
  if (it != remaps_.end()) return *it->second;
  auto remap = std::make_unique<Remap>();
  // The undistorted extent of the image: the rays of every border pixel.
  Camera centred = camera;
  centred.cam_from_world = Rigid3d();
  std::vector<Eigen::Vector2d> rays(static_cast<size_t>(camera.width) * camera.height,
                                    Eigen::Vector2d::Constant(NAN));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const UnprojectResult r = UnprojectPixel(centred, Eigen::Vector2d(x, y));
      if (!r.converged) continue;
      rays[static_cast<size_t>(y) * camera.width + x] = r.normalized;
      x0 = std::min(x0, r.normalized.x());
      x1 = std::max(x1, r.normalized.x());
      y0 = std::min(y0, r.normalized.y());
      y1 = std::max(y1, r.normalized.y());
    }
  }
  if (!(x1 > x0 && y1 > y0)) {
    ThrowInputError("camera " + camera.name, "intrinsics, distortion",
                    "no pixel of the image unprojects through this lens; check the coefficients");
  }
  Camera& p = remap->pinhole;
  p = camera;
  p.cam_from_world = Rigid3d();  // the pose belongs to each call, not to the cached lens
  p.model = DistortionModel::kNone;
  p.distortion.fill(0.0);
  p.fx = camera.fx * options.oversample;
  p.fy = camera.fy * options.oversample;
  p.cx = -x0 * p.fx + 1;
  p.cy = -y0 * p.fy + 1;
  constexpr double kMaxPinholeSide = 8192;
  const double width = std::ceil((x1 - x0) * p.fx) + 3, height = std::ceil((y1 - y0) * p.fy) + 3;
  if (width > kMaxPinholeSide || height > kMaxPinholeSide) {
    const std::string size = FormatDouble(width) + "x" + FormatDouble(height);
    ThrowInputError("camera " + camera.name, "distortion",
                    "the lens spreads the image over " + size + " pinhole pixels (at most " +
                        FormatDouble(kMaxPinholeSide) + " a side): " +
                        (options.oversample > 1
                             ? "lower --oversample (now " + std::to_string(options.oversample) + ")"
                             : std::string("lower --size, or check the distortion coefficients")));
  }
  p.width = static_cast<int>(width);
  p.height = static_cast<int>(height);
  remap->source.assign(rays.size(), -1);
  for (size_t i = 0; i < rays.size(); ++i) {
    if (!std::isfinite(rays[i].x())) continue;
    const long u = std::lround(p.fx * rays[i].x() + p.cx),
               v = std::lround(p.fy * rays[i].y() + p.cy);
    if (u >= 0 && v >= 0 && u < p.width && v < p.height)
      remap->source[i] = static_cast<int>(v * p.width + u);
  }
  return *remaps_.emplace(k, std::move(remap)).first->second;
}

LabelImages LabelRenderer::Render(const Camera& camera, const BodyModel& model,
                                  const std::vector<Eigen::Vector3d>& vertices,
                                  const LabelRenderOptions& options) {
  LabelImages out;
  Render(camera, model, vertices, options, &out);
  return out;
}

void LabelRenderer::Render(const Camera& camera, const BodyModel& model,
                           const std::vector<Eigen::Vector3d>& vertices,
                           const LabelRenderOptions& options, LabelImages* labels) {
  std::string why;
  D3P_REQUIRE(options.Check(&why)) << why;
  CheckCameraOrThrow(camera, "label renderer");
  if (camera.model == DistortionModel::kNone) {
    Rasterize(camera, model, vertices, options);
    DeriveLabels(model, nullptr, camera.width, camera.height, labels);
    return;
  }
  const Remap& remap = RemapFor(camera, options);
  Camera pinhole = remap.pinhole;
  pinhole.name = camera.name;
  pinhole.cam_from_world = camera.cam_from_world;
  Rasterize(pinhole, model, vertices, options);
  DeriveLabels(model, &remap.source, camera.width, camera.height, labels);
}

Eigen::Vector3d LabelSurfacePoint(const LabelImages& labels, const BodyModel& model,
                                  const std::vector<Eigen::Vector3d>& vertices, int x, int y) {
  const int f = labels.face.at<int>(y, x);
  D3P_REQUIRE(f > 0) << "pixel (" << x << ", " << y << ") is background";
  const cv::Vec3f b = labels.barycentric.at<cv::Vec3f>(y, x);
  const auto& t = model.triangles[f - 1];
  return b[0] * vertices[t[0]] + b[1] * vertices[t[1]] + b[2] * vertices[t[2]];
}

}  // namespace d3p
