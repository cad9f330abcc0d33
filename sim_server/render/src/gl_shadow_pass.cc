#include "gl_shadow_pass.h"

#include <stdexcept>
#include <string>

#include "gl_program.h"
#include "shaded_program.h"

namespace reach::render {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_position, 1.0); }
)";

constexpr const char* kFragmentShader = R"(#version 330 core
void main() {}
)";

}  // namespace

GlShadowPass::GlShadowPass() {
  static_assert(ShadedProgram::kPositionAttrib == 0, "the depth program reads location 0");
  program_ = buildProgram(kVertexShader, kFragmentShader);
  mvp_ = glGetUniformLocation(program_, "u_mvp");
  glGenFramebuffers(1, &fbo_);
  glGenTextures(1, &texture_);
}

GlShadowPass::~GlShadowPass() {
  glDeleteTextures(1, &texture_);
  glDeleteFramebuffers(1, &fbo_);
  glDeleteProgram(program_);
}

void GlShadowPass::begin(const LightCamera& camera) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  if (camera.side != side_) {
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, camera.side, camera.side, 0,
                 GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    // Read with texelFetch only; filtering happens in the shader (as on the CPU).
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, texture_, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      side_ = 0;
      throw std::runtime_error("GL shadow framebuffer incomplete at " +
                               std::to_string(camera.side) + " (status " + std::to_string(status) +
                               ")");
    }
    side_ = camera.side;
  }
  glViewport(0, 0, camera.side, camera.side);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glCullFace(GL_FRONT);
  glUseProgram(program_);
}

void GlShadowPass::setMvp(const float* mvp) const { glUniformMatrix4fv(mvp_, 1, GL_FALSE, mvp); }

void GlShadowPass::end(GLuint unit) const {
  glCullFace(GL_BACK);
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glActiveTexture(GL_TEXTURE0);
}

}  // namespace reach::render
