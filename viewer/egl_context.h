// A headless OpenGL 4.5 core context through EGL's surfaceless platform (Mesa): no window,
// no display server; drawing goes into framebuffer objects. Current on the creating thread;
// contexts may nest (the one current before is current again when a nested one ends).
#pragma once

#include <string>

namespace ca {

class HeadlessContext {
 public:
  // debug: a debug context with KHR_debug output routed into gl::check (tests).
  // Throws gl::GlError saying which EGL step failed and the EGL error code.
  explicit HeadlessContext(bool debug = false);
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  // "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6"
  std::string renderer() const;

 private:
  void* display_ = nullptr;   // EGLDisplay
  void* context_ = nullptr;   // EGLContext
  void* previous_ = nullptr;  // the context current when this one was made, current again after it
};

}  // namespace ca
