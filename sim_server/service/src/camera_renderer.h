#pragma once
// Renders a session's shapes into a CameraResponse. The renderer is created on the first
// request; asked for OpenGL on a machine without EGL, the server still serves everything
// else and Camera answers FAILED_PRECONDITION with the reason (auto falls back to the CPU).
#include <grpcpp/support/status.h>

#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "reach/common/camera.h"
#include "reach/render/renderer.h"
#include "reach/sim/geometry.h"
#include "reach/sim/view_conditions.h"
#include "reach/v1/reach.pb.h"

namespace reach::service {

// How one frame is taken: by which camera, reported as which, under which light, through
// which sensor (with the frame's noise seed).
struct FrameSpec {
  CameraParams taken;
  CameraParams reported;
  sim::Lighting lighting;
  sim::SensorParams sensor;
  std::uint64_t noise_seed = 0;
};

class CameraRenderer {
 public:
  explicit CameraRenderer(render::Renderer::Backend backend);
  ~CameraRenderer();

  grpc::Status render(std::span<const sim::PosedShape> shapes, const FrameSpec& frame,
                      const v1::CameraRequest& request, v1::CameraResponse* response);
  // OK, or FAILED_PRECONDITION saying why this machine cannot render (checked before a
  // batch runs, so that a batch with frames fails before any item changes a session).
  grpc::Status available();

 private:
  // nullptr (and *why set) when no renderer can be made on this machine.
  render::Renderer* renderer(std::string* why);

  render::Renderer::Backend backend_;
  std::mutex mu_;
  bool tried_ = false;
  std::string failure_;
  std::unique_ptr<render::Renderer> renderer_;
};

}  // namespace reach::service
