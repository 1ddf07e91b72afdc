#pragma once

// One OSMesa OpenGL core-profile context with its own RGBA framebuffer, for
// headless rendering (Mesa's llvmpipe). Create it once and reuse it: creating
// contexts is slow. Not thread-safe: use a context from one thread at a time.

#include <memory>
#include <string>

namespace d3p {

class OffscreenContext {
 public:
  // Throws d3p::Error when no context can be made (names the GL version asked for).
  static std::unique_ptr<OffscreenContext> Create(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  // Makes the context current with a framebuffer of this size (reallocated if it changed).
  void MakeCurrent(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& renderer() const {
    return renderer_;
  }  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  const std::string& version() const { return version_; }  // GL_VERSION

 private:
  OffscreenContext() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_ = 0, height_ = 0;
  std::string renderer_, version_;
};

}  // namespace d3p
