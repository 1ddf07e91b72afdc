#include "iuv_render/gl_program.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

#include "core/error.h"

namespace d3p {
namespace {

GLuint Compile(GLenum type, const char* source, std::string_view what) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    throw Error(std::string(what) + ": shader does not compile: " + log);
  }
  return shader;
}

}  // namespace

unsigned LinkShaderProgram(const char* vertex_source, const char* fragment_source,
                           std::string_view what) {
  const GLuint vs = Compile(GL_VERTEX_SHADER, vertex_source, what);
  const GLuint fs = Compile(GL_FRAGMENT_SHADER, fragment_source, what);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof(log), nullptr, log);
    glDeleteProgram(program);
    throw Error(std::string(what) + ": shader program does not link: " + log);
  }
  return program;
}

}  // namespace d3p
