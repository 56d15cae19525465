#include "viewer/gl.h"

#include <sstream>
#include <vector>

namespace ca::gl {

namespace {

// The first KHR_debug error since the last check (the callback may not throw through GL).
thread_local std::string pending_debug_error;

const char* error_name(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    default:
      return "unknown GL error";
  }
}

void APIENTRY debug_callback(GLenum /*source*/, GLenum type, GLuint id, GLenum severity,
                             GLsizei length, const GLchar* message, const void* /*user*/) {
  if (type != GL_DEBUG_TYPE_ERROR && severity != GL_DEBUG_SEVERITY_HIGH) return;
  if (!pending_debug_error.empty()) return;
  std::ostringstream s;
  s << "KHR_debug message " << id << ": " << std::string(message, static_cast<std::size_t>(length));
  pending_debug_error = s.str();
}

std::string shader_log(GLuint shader) {
  GLint n = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &n);
  std::vector<char> log(static_cast<std::size_t>(n) + 1, '\0');
  glGetShaderInfoLog(shader, n, nullptr, log.data());
  return log.data();
}

std::string program_log(GLuint program) {
  GLint n = 0;
  glGetProgramiv(program, GL_INFO_LOG_LENGTH, &n);
  std::vector<char> log(static_cast<std::size_t>(n) + 1, '\0');
  glGetProgramInfoLog(program, n, nullptr, log.data());
  return log.data();
}

Handle<ShaderTraits> compile(GLenum stage, const std::string& source) {
  Handle<ShaderTraits> shader(glCreateShader(stage));
  check("glCreateShader", __FILE__, __LINE__);
  const char* text = source.c_str();
  CA_GL(glShaderSource(shader.id(), 1, &text, nullptr));
  CA_GL(glCompileShader(shader.id()));
  GLint ok = 0;
  CA_GL(glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok));
  if (!ok) {
    // The numbered source makes the log's line numbers usable.
    std::ostringstream s;
    s << "shader compilation failed:\n" << shader_log(shader.id()) << "\nsource:\n";
    std::istringstream lines(source);
    std::string line;
    for (int n = 1; std::getline(lines, line); ++n) s << n << ": " << line << "\n";
    throw GlError(s.str());
  }
  return shader;
}

Handle<ProgramTraits> link(std::initializer_list<GLuint> shaders) {
  Handle<ProgramTraits> program(glCreateProgram());
  check("glCreateProgram", __FILE__, __LINE__);
  for (GLuint s : shaders) CA_GL(glAttachShader(program.id(), s));
  CA_GL(glLinkProgram(program.id()));
  GLint ok = 0;
  CA_GL(glGetProgramiv(program.id(), GL_LINK_STATUS, &ok));
  if (!ok) throw GlError("program link failed:\n" + program_log(program.id()));
  return program;
}

}  // namespace

void check(const char* what, const char* file, int line) {
  const GLenum e = glGetError();
  if (e == GL_NO_ERROR && pending_debug_error.empty()) return;
  std::ostringstream s;
  s << file << ":" << line << ": " << what << ": ";
  if (e != GL_NO_ERROR) s << error_name(e);
  if (!pending_debug_error.empty()) s << (e != GL_NO_ERROR ? "; " : "") << pending_debug_error;
  pending_debug_error.clear();
  while (glGetError() != GL_NO_ERROR) {
  }
  throw GlError(s.str());
}

void enable_debug_output() {
  CA_GL(glEnable(GL_DEBUG_OUTPUT));
  CA_GL(glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS));
  CA_GL(glDebugMessageCallback(debug_callback, nullptr));
  CA_GL(glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE));
}

Buffer::Buffer(std::size_t bytes, const void* data) : bytes_(bytes == 0 ? 4 : bytes) {
  GLuint id = 0;
  CA_GL(glCreateBuffers(1, &id));
  h_ = Handle<BufferTraits>(id);
  const unsigned zero = 0;
  CA_GL(glNamedBufferStorage(id, static_cast<GLsizeiptr>(bytes_), bytes == 0 ? &zero : data,
                             GL_DYNAMIC_STORAGE_BIT));
}

void Buffer::upload(std::size_t offset, std::size_t bytes, const void* data) {
  if (bytes == 0) return;
  CA_GL(glNamedBufferSubData(h_.id(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes),
                             data));
}

void Buffer::download(std::size_t offset, std::size_t bytes, void* data) const {
  if (bytes == 0) return;
  CA_GL(glGetNamedBufferSubData(h_.id(), static_cast<GLintptr>(offset),
                                static_cast<GLsizeiptr>(bytes), data));
}

void Buffer::bind_storage(GLuint binding) const {
  CA_GL(glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, h_.id()));
}

Texture2D::Texture2D(GLenum internal_format, int width, int height) {
  GLuint id = 0;
  CA_GL(glCreateTextures(GL_TEXTURE_2D, 1, &id));
  h_ = Handle<TextureTraits>(id);
  CA_GL(glTextureStorage2D(id, 1, internal_format, width, height));
  CA_GL(glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST));
  CA_GL(glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST));
}

Framebuffer::Framebuffer() {
  GLuint id = 0;
  CA_GL(glCreateFramebuffers(1, &id));
  h_ = Handle<FramebufferTraits>(id);
}

void Framebuffer::attach(GLenum attachment, const Texture2D& texture) {
  CA_GL(glNamedFramebufferTexture(h_.id(), attachment, texture.id(), 0));
}

void Framebuffer::check_complete() const {
  GLenum status = 0;
  CA_GL(status = glCheckNamedFramebufferStatus(h_.id(), GL_FRAMEBUFFER));
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    std::ostringstream s;
    s << "framebuffer incomplete: status 0x" << std::hex << status;
    throw GlError(s.str());
  }
}

VertexArray::VertexArray() {
  GLuint id = 0;
  CA_GL(glCreateVertexArrays(1, &id));
  h_ = Handle<VertexArrayTraits>(id);
}

Program Program::compute(const std::string& source) {
  const Handle<ShaderTraits> cs = compile(GL_COMPUTE_SHADER, source);
  Program p;
  p.h_ = link({cs.id()});
  return p;
}

Program Program::graphics(const std::string& vertex, const std::string& fragment) {
  const Handle<ShaderTraits> vs = compile(GL_VERTEX_SHADER, vertex);
  const Handle<ShaderTraits> fs = compile(GL_FRAGMENT_SHADER, fragment);
  Program p;
  p.h_ = link({vs.id(), fs.id()});
  return p;
}

void Program::use() const { CA_GL(glUseProgram(h_.id())); }

GLint Program::uniform(const char* name) const {
  GLint loc = -1;
  CA_GL(loc = glGetUniformLocation(h_.id(), name));
  return loc;
}

}  // namespace ca::gl
