#include "reach/render/renderer.h"

#include "threaded_renderer.h"

namespace reach::render {

std::unique_ptr<Renderer> Renderer::create() { return std::make_unique<ThreadedRenderer>(); }

Image Renderer::render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                       bool with_depth) {
  Image image;
  renderInto(shapes, camera, with_depth, image);
  return image;
}

}  // namespace reach::render
