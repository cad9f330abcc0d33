#pragma once
// The reach.v1.ReachSim service: validates each request, then translates it onto the
// session's reach::sim::SimWorld (and reach::render for Camera). Included only by the
// server and by service tests/benchmarks, since it pulls in the gRPC headers.
#include <cstddef>
#include <memory>

#include "reach/render/renderer.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/v1/reach.grpc.pb.h"

namespace reach::service {

struct ServiceConfig {
  std::size_t max_sessions = 64;
  double idle_timeout_s = 600.0;  // <= 0: sessions never expire
  int batch_threads = 1;
  std::size_t max_batch_items = 256;
  render::Renderer::Backend renderer = render::Renderer::Backend::kAuto;
};

class SimService final : public v1::ReachSim::Service {
 public:
  SimService(std::shared_ptr<const sim::RobotModel> model,
             std::shared_ptr<const sim::SceneConfig> scene, const ServiceConfig& config);
  ~SimService() override;

  // The context argument is unused, so in-process callers (benchmarks) may pass nullptr.
  grpc::Status GetSpec(grpc::ServerContext* ctx, const v1::GetSpecRequest* req,
                       v1::Spec* resp) override;
  grpc::Status CreateSession(grpc::ServerContext* ctx, const v1::CreateSessionRequest* req,
                             v1::CreateSessionResponse* resp) override;
  grpc::Status CloseSession(grpc::ServerContext* ctx, const v1::CloseSessionRequest* req,
                            v1::CloseSessionResponse* resp) override;
  grpc::Status Reset(grpc::ServerContext* ctx, const v1::ResetRequest* req,
                     v1::ResetResponse* resp) override;
  grpc::Status Execute(grpc::ServerContext* ctx, const v1::ExecuteRequest* req,
                       v1::ExecuteResponse* resp) override;
  grpc::Status Observe(grpc::ServerContext* ctx, const v1::ObserveRequest* req,
                       v1::ObserveResponse* resp) override;
  grpc::Status Camera(grpc::ServerContext* ctx, const v1::CameraRequest* req,
                      v1::CameraResponse* resp) override;
  grpc::Status BatchStep(grpc::ServerContext* ctx, const v1::BatchStepRequest* req,
                         v1::BatchStepResponse* resp) override;

  // Largest response the service may send (a maximal camera image with depth), so the
  // server and clients can size their message limits.
  std::size_t maxResponseBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach::service
