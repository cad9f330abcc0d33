#pragma once
// An EGL display + OpenGL 3.3 core context with no surface (rendering goes to an FBO).
#include <EGL/egl.h>

#include <string>

namespace reach::render {

class EglContext {
 public:
  // Prefers a hardware EGL device, then Mesa's surfaceless platform, then the default
  // display. Throws std::runtime_error naming what failed.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Binds the context to the calling thread (it stays bound until release()).
  void makeCurrent();
  void release();
  // Which EGL platform provided the display, for diagnostics.
  const std::string& platform() const { return platform_; }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  std::string platform_;
};

}  // namespace reach::render
