#pragma once
// Thread-safe offscreen renderer. EGL contexts are current per thread, so one dedicated render
// thread owns the context and serves callers from a queue; any number of threads may call
// render() at once (frames are produced one after another).
#include <memory>
#include <span>
#include <string>

#include "reach/common/camera.h"
#include "reach/render/image.h"
#include "reach/sim/geometry.h"
#include "reach/sim/view_conditions.h"

namespace reach::render {

class Renderer {
 public:
  // kOpenGl: offscreen OpenGL 3.3 through EGL (a GPU driver, or Mesa's llvmpipe); kCpu: the
  // same scene rasterised on the CPU (no EGL needed); kAuto: OpenGL where it can be made, else
  // the CPU.
  enum class Backend { kAuto, kOpenGl, kCpu };
  // Throws std::runtime_error for kOpenGl when no EGL display or OpenGL 3.3 core context can
  // be made.
  static std::unique_ptr<Renderer> create(Backend backend = Backend::kAuto);
  virtual ~Renderer() = default;

  // Throws std::invalid_argument for sizes outside [1, 4096], non-finite camera values or
  // lighting outside validateLighting's ranges, and std::runtime_error if GL fails.
  Image render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
               const sim::Lighting& lighting, bool with_depth);
  // Same, reusing out's buffers (no allocation when the size repeats). out.depth is cleared
  // when depth is not requested.
  virtual void renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                          const sim::Lighting& lighting, bool with_depth, Image& out) = 0;
  // Under the default Lighting{}: the fixed look every frame had before lighting was
  // configurable.
  Image render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
               bool with_depth);
  void renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                  bool with_depth, Image& out);
  // GL_RENDERER of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual std::string description() const = 0;

  static constexpr int kMaxSide = 4096;

 protected:
  Renderer() = default;
};

// Throw std::invalid_argument with a message naming the bad field.
void validateCamera(const CameraParams& camera);
// Finite values, a non-zero direction, intensity in [0, 4], ambient in [0, 1], specular in
// [0, 2], shininess in [1, 512], colour channels in [0, 4], background channels in [0, 1].
void validateLighting(const sim::Lighting& lighting);

}  // namespace reach::render
