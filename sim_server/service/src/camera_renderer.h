#pragma once
// Renders a session's shapes into a CameraResponse. The EGL renderer is created on the
// first request, so a server on a machine without EGL still serves everything else and
// Camera answers FAILED_PRECONDITION with the reason.
#include <grpcpp/support/status.h>

#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "reach/common/camera.h"
#include "reach/sim/geometry.h"
#include "reach/v1/reach.pb.h"

namespace reach::render {
class Renderer;
}

namespace reach::service {

class CameraRenderer {
 public:
  CameraRenderer();
  ~CameraRenderer();

  grpc::Status render(std::span<const sim::PosedShape> shapes, const CameraParams& params,
                      const v1::CameraRequest& request, v1::CameraResponse* response);
  // OK, or FAILED_PRECONDITION saying why this machine cannot render (checked before a
  // batch runs, so that a batch with frames fails before any item changes a session).
  grpc::Status available();

 private:
  // nullptr (and *why set) when no renderer can be made on this machine.
  render::Renderer* renderer(std::string* why);

  std::mutex mu_;
  bool tried_ = false;
  std::string failure_;
  std::unique_ptr<render::Renderer> renderer_;
};

}  // namespace reach::service
