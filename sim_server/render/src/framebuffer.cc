#include "framebuffer.h"

#include <stdexcept>
#include <string>

namespace reach::render {

Framebuffer::Framebuffer() {
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &color_);
  glGenRenderbuffers(1, &depth_);
}

Framebuffer::~Framebuffer() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &color_);
  glDeleteRenderbuffers(1, &depth_);
}

void Framebuffer::bind(int width, int height) {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  if (width == width_ && height == height_) return;
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    width_ = height_ = 0;
    throw std::runtime_error("GL framebuffer incomplete at " + std::to_string(width) + "x" +
                             std::to_string(height) + " (status " + std::to_string(status) + ")");
  }
  width_ = width;
  height_ = height;
}

}  // namespace reach::render
