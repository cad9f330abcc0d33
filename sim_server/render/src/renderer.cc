#include "reach/render/renderer.h"

#include <exception>

#include "cpu_renderer.h"
#include "threaded_renderer.h"

namespace reach::render {

std::unique_ptr<Renderer> Renderer::create(Backend backend) {
  if (backend == Backend::kCpu) return std::make_unique<CpuRenderer>("");
  if (backend == Backend::kOpenGl) return std::make_unique<ThreadedRenderer>();
  try {
    return std::make_unique<ThreadedRenderer>();
  } catch (const std::exception& e) {
    return std::make_unique<CpuRenderer>(e.what());
  }
}

Image Renderer::render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                       const sim::Lighting& lighting, bool with_depth) {
  Image image;
  renderInto(shapes, camera, lighting, with_depth, image);
  return image;
}

Image Renderer::render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                       bool with_depth) {
  return render(shapes, camera, sim::Lighting{}, with_depth);
}

void Renderer::renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                          bool with_depth, Image& out) {
  renderInto(shapes, camera, sim::Lighting{}, with_depth, out);
}

}  // namespace reach::render
