#include "camera_renderer.h"

#include <spdlog/spdlog.h>

#include <bit>
#include <exception>

#include "proto_convert.h"
#include "reach/render/png_codec.h"
#include "reach/render/renderer.h"
#include "reach/render/sensor_effects.h"

namespace reach::service {
namespace {

static_assert(std::endian::native == std::endian::little,
              "depth bytes are sent as the host's float32; add a byte swap on big-endian hosts");

void fillGeometry(const CameraParams& params, v1::CameraResponse* response) {
  const Intrinsics k = intrinsicsFor(params);
  auto* ki = response->mutable_intrinsics();
  ki->set_fx(k.fx);
  ki->set_fy(k.fy);
  ki->set_cx(k.cx);
  ki->set_cy(k.cy);
  const Eigen::Isometry3d world_from_cam = worldFromCamera(params);
  toProto(world_from_cam.translation(), response->mutable_camera_position());
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) response->add_camera_rotation(world_from_cam.linear()(r, c));
  }
}

}  // namespace

CameraRenderer::CameraRenderer(render::Renderer::Backend backend) : backend_(backend) {}
CameraRenderer::~CameraRenderer() = default;

render::Renderer* CameraRenderer::renderer(std::string* why) {
  std::lock_guard lock(mu_);
  if (!tried_) {
    tried_ = true;
    try {
      renderer_ = render::Renderer::create(backend_);
      spdlog::info("camera renderer: {}", renderer_->description());
    } catch (const std::exception& e) {
      failure_ = e.what();
      spdlog::warn("no camera renderer on this machine: {}", failure_);
    }
  }
  if (!renderer_) *why = failure_;
  return renderer_.get();
}

grpc::Status CameraRenderer::available() {
  std::string why;
  if (renderer(&why)) return grpc::Status::OK;
  return {grpc::StatusCode::FAILED_PRECONDITION,
          "this server cannot render camera images (no offscreen OpenGL): " + why};
}

grpc::Status CameraRenderer::render(std::span<const sim::PosedShape> shapes, const FrameSpec& frame,
                                    const v1::CameraRequest& request,
                                    v1::CameraResponse* response) {
  std::string why;
  render::Renderer* r = renderer(&why);
  if (!r) return available();
  render::Image image = r->render(shapes, frame.taken, frame.lighting, request.depth());
  if (frame.sensor.any()) render::applySensor(frame.sensor, frame.noise_seed, image);
  response->set_width(static_cast<unsigned>(image.width));
  response->set_height(static_cast<unsigned>(image.height));
  response->set_encoding(request.encoding());
  if (request.encoding() == v1::IMAGE_ENCODING_PNG) {
    response->set_rgb(render::encodePng(image));
  } else {
    response->set_rgb(reinterpret_cast<const char*>(image.rgb.data()), image.rgb.size());
  }
  if (request.depth()) {
    response->set_depth(reinterpret_cast<const char*>(image.depth.data()),
                        image.depth.size() * sizeof(float));
  }
  fillGeometry(frame.reported, response);
  return grpc::Status::OK;
}

}  // namespace reach::service
