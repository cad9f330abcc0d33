#pragma once
// The GL half of shadow_map.h: a depth-only pass from the light's orthographic camera into a
// depth texture, which the shaded program then samples. Call on the GL context's thread.
#include <Eigen/Core>

#include "gl_headers.h"
#include "shadow_map.h"

namespace reach::render {

class GlShadowPass {
 public:
  // Throws std::runtime_error with the GLSL log if the depth program does not build.
  GlShadowPass();
  ~GlShadowPass();
  GlShadowPass(const GlShadowPass&) = delete;
  GlShadowPass& operator=(const GlShadowPass&) = delete;

  // Binds the map's framebuffer at camera.side, clears it and culls front faces; the caller
  // then draws every mesh with setMvp() before each. Throws std::runtime_error if the
  // framebuffer is incomplete.
  void begin(const LightCamera& camera);
  // Column-major 4x4 light-clip-from-model.
  void setMvp(const float* mvp) const;
  // Back to back-face culling; the map is bound to texture unit `unit` for the shaded pass.
  void end(GLuint unit) const;

 private:
  GLuint program_ = 0, fbo_ = 0, texture_ = 0;
  GLint mvp_ = -1;
  int side_ = 0;
};

}  // namespace reach::render
