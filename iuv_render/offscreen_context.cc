#include "iuv_render/offscreen_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <vector>

#include "core/error.h"

namespace d3p {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;  // RGBA, bottom row first (OpenGL order)
};

std::unique_ptr<OffscreenContext> OffscreenContext::Create(int width, int height) {
  D3P_REQUIRE(width > 0 && height > 0) << "framebuffer size " << width << "x" << height;
  std::unique_ptr<OffscreenContext> c(new OffscreenContext);
  c->impl_ = std::make_unique<Impl>();
  const int attributes[] = {OSMESA_FORMAT,
                            OSMESA_RGBA,
                            OSMESA_DEPTH_BITS,
                            24,
                            OSMESA_PROFILE,
                            OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION,
                            3,
                            OSMESA_CONTEXT_MINOR_VERSION,
                            3,
                            0};
  c->impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!c->impl_->context) throw Error("OSMesa: cannot create an OpenGL 3.3 core-profile context");
  c->MakeCurrent(width, height);
  c->renderer_ = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  c->version_ = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return c;
}

OffscreenContext::~OffscreenContext() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

void OffscreenContext::MakeCurrent(int width, int height) {
  if (width != width_ || height != height_) {
    impl_->buffer.assign(static_cast<size_t>(width) * height * 4, 0);
    width_ = width;
    height_ = height;
  }
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
    throw Error("OSMesa: cannot make the context current at " + std::to_string(width) + "x" +
                std::to_string(height));
  }
}

}  // namespace d3p
