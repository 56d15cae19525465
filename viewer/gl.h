// Checked OpenGL 4.5 core: an error macro that turns every GL error (glGetError and, where
// enabled, KHR_debug messages of type error) into a GlError exception, and move-only RAII
// owners for the GL objects the viewer makes. Needs a current context on the calling thread
// (viewer/egl_context.h headless, or a GLFW window later).
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace ca::gl {

class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws GlError naming `what` and the place if glGetError reports anything or the debug
// callback has recorded an error since the last check.
void check(const char* what, const char* file, int line);

// Routes KHR_debug output (synchronous) into check(): errors become exceptions at the next
// checked call. Needs a context created with the debug flag for full coverage.
void enable_debug_output();

}  // namespace ca::gl

// Every GL call of the viewer goes through CA_GL: CA_GL(glBindBuffer(GL_ARRAY_BUFFER, b)).
#define CA_GL(call)                             \
  do {                                          \
    call;                                       \
    ::ca::gl::check(#call, __FILE__, __LINE__); \
  } while (0)

namespace ca::gl {

// A GL name with its deleter; never throws on destruction.
template <class Traits>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_ != 0) Traits::destroy(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

struct BufferTraits {
  static void destroy(GLuint id) { glDeleteBuffers(1, &id); }
};
struct TextureTraits {
  static void destroy(GLuint id) { glDeleteTextures(1, &id); }
};
struct FramebufferTraits {
  static void destroy(GLuint id) { glDeleteFramebuffers(1, &id); }
};
struct VertexArrayTraits {
  static void destroy(GLuint id) { glDeleteVertexArrays(1, &id); }
};
struct ShaderTraits {
  static void destroy(GLuint id) { glDeleteShader(id); }
};
struct ProgramTraits {
  static void destroy(GLuint id) { glDeleteProgram(id); }
};

// An immutable-storage buffer (glNamedBufferStorage), dynamic so that it can be updated.
class Buffer {
 public:
  Buffer() = default;
  // `bytes` may be 0: a 4-byte buffer is made, so that binding it is always valid.
  explicit Buffer(std::size_t bytes, const void* data = nullptr);
  GLuint id() const { return h_.id(); }
  std::size_t bytes() const { return bytes_; }
  void upload(std::size_t offset, std::size_t bytes, const void* data);
  void download(std::size_t offset, std::size_t bytes, void* data) const;
  void bind_storage(GLuint binding) const;

 private:
  Handle<BufferTraits> h_;
  std::size_t bytes_ = 0;
};

class Texture2D {
 public:
  Texture2D() = default;
  Texture2D(GLenum internal_format, int width, int height);
  GLuint id() const { return h_.id(); }

 private:
  Handle<TextureTraits> h_;
};

// A framebuffer with its attachments checked for completeness.
class Framebuffer {
 public:
  Framebuffer();
  GLuint id() const { return h_.id(); }
  void attach(GLenum attachment, const Texture2D& texture);
  void check_complete() const;

 private:
  Handle<FramebufferTraits> h_;
};

class VertexArray {
 public:
  VertexArray();
  GLuint id() const { return h_.id(); }

 private:
  Handle<VertexArrayTraits> h_;
};

// A linked program; compile and link logs go into the GlError message.
class Program {
 public:
  Program() = default;
  static Program compute(const std::string& source);
  static Program graphics(const std::string& vertex, const std::string& fragment);
  GLuint id() const { return h_.id(); }
  void use() const;
  GLint uniform(const char* name) const;  // -1 (ignored by glUniform) if unused

 private:
  Handle<ProgramTraits> h_;
};

}  // namespace ca::gl
