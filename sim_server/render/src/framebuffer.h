#pragma once
// Offscreen target: RGBA8 colour + 24-bit depth renderbuffers, reallocated only when the
// requested size changes.
#include "gl_headers.h"

namespace reach::render {

class Framebuffer {
 public:
  Framebuffer();
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  // Binds for drawing and reading at width x height. Throws std::runtime_error if incomplete.
  void bind(int width, int height);

 private:
  GLuint fbo_ = 0, color_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace reach::render
