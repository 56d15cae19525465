#include "viewer/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <sstream>

#include "viewer/gl.h"

namespace ca {

namespace {

[[noreturn]] void egl_fail(const char* step) {
  std::ostringstream s;
  s << "EGL headless context: " << step << " failed (EGL error 0x" << std::hex << eglGetError()
    << "); is Mesa's EGL (libegl-mesa0) installed?";
  throw gl::GlError(s.str());
}

EGLDisplay surfaceless_display() {
  // eglGetPlatformDisplay is EGL 1.5; the EXT entry point covers older loaders.
  EGLDisplay d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d != EGL_NO_DISPLAY) return d;
  auto get_ext = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_ext != nullptr) d = get_ext(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d == EGL_NO_DISPLAY) egl_fail("eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)");
  return d;
}

// Contexts alive on the surfaceless display: eglTerminate would end all of them, so only the
// last one terminates it.
int live_contexts = 0;

}  // namespace

HeadlessContext::HeadlessContext(bool debug) {
  EGLDisplay display = surfaceless_display();
  previous_ = eglGetCurrentContext();
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) egl_fail("eglInitialize");
  display_ = display;
  if (!eglBindAPI(EGL_OPENGL_API)) egl_fail("eglBindAPI(EGL_OPENGL_API)");
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_CONTEXT_OPENGL_DEBUG,
                               debug ? EGL_TRUE : EGL_FALSE,
                               EGL_NONE};
  // No config and no surface: EGL_KHR_no_config_context + EGL_KHR_surfaceless_context.
  EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) {
    if (live_contexts == 0) eglTerminate(display);
    egl_fail("eglCreateContext(OpenGL 4.5 core)");
  }
  context_ = context;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    eglDestroyContext(display, context);
    if (live_contexts == 0) eglTerminate(display);
    egl_fail("eglMakeCurrent");
  }
  ++live_contexts;
  if (debug) gl::enable_debug_output();
}

HeadlessContext::~HeadlessContext() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
  if (--live_contexts == 0) {
    eglTerminate(display_);
  } else if (previous_ != EGL_NO_CONTEXT) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE,
                   previous_);  // the one made before this
  }
}

std::string HeadlessContext::renderer() const {
  const auto* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  gl::check("glGetString", __FILE__, __LINE__);
  return std::string(r ? r : "?") + " | " + (v ? v : "?");
}

}  // namespace ca
