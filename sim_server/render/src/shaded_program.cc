#include "shaded_program.h"

#include <stdexcept>
#include <string>

namespace reach::render {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_mvp;
uniform mat3 u_normal;
out vec3 v_normal;
void main() {
  v_normal = u_normal * a_normal;
  gl_Position = u_mvp * vec4(a_position, 1.0);
}
)";

// The light comes from above and slightly aside, so horizontal tops (the target's blue cap)
// stay near full brightness while vertical faces remain distinguishable.
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_normal;
uniform vec4 u_color;
out vec4 frag_color;
const vec3 kLightDir = normalize(vec3(0.25, 0.15, 1.0));
const float kAmbient = 0.35;
void main() {
  float lambert = max(dot(normalize(v_normal), kLightDir), 0.0);
  frag_color = vec4(u_color.rgb * (kAmbient + (1.0 - kAmbient) * lambert), 1.0);
}
)";

GLuint compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("GLSL compile failed: ") + log);
  }
  return shader;
}

}  // namespace

ShadedProgram::ShadedProgram() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetProgramInfoLog(program_, sizeof log, nullptr, log);
    glDeleteProgram(program_);
    throw std::runtime_error(std::string("GLSL link failed: ") + log);
  }
  mvp_ = glGetUniformLocation(program_, "u_mvp");
  normal_ = glGetUniformLocation(program_, "u_normal");
  color_ = glGetUniformLocation(program_, "u_color");
}

ShadedProgram::~ShadedProgram() { glDeleteProgram(program_); }

void ShadedProgram::use() const { glUseProgram(program_); }

void ShadedProgram::setShape(const float* mvp, const float* normal_matrix,
                             const float* rgba) const {
  glUniformMatrix4fv(mvp_, 1, GL_FALSE, mvp);
  glUniformMatrix3fv(normal_, 1, GL_FALSE, normal_matrix);
  glUniform4fv(color_, 1, rgba);
}

}  // namespace reach::render
