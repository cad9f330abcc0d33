#include "token_guard.h"

#include <spdlog/spdlog.h>

#include "reach/common/rpc_security.h"

namespace reach::service {

TokenGuard::TokenGuard(v1::ReachSim::Service& inner, std::string_view token) : inner_(inner) {
  expected_ = rpc::kBearerPrefix;
  expected_ += token;
}

grpc::Status TokenGuard::check(const grpc::ServerContext* ctx, const char* rpc) const {
  static const std::string kHowTo =
      "send the metadata 'authorization: Bearer <token>' with the server's token "
      "(reach-agent: --token-file FILE or the REACH_TOKEN environment variable)";
  if (ctx == nullptr) return {grpc::StatusCode::UNAUTHENTICATED, "no call context"};
  const auto& metadata = ctx->client_metadata();
  const auto it = metadata.find(std::string(rpc::kAuthorizationKey));
  if (it == metadata.end()) {
    spdlog::warn("{} from {}: no token", rpc, ctx->peer());
    return {grpc::StatusCode::UNAUTHENTICATED, "this reach-server requires a token: " + kHowTo};
  }
  if (!rpc::constantTimeEqual({it->second.data(), it->second.size()}, expected_)) {
    spdlog::warn("{} from {}: wrong token", rpc, ctx->peer());
    return {grpc::StatusCode::UNAUTHENTICATED,
            "the token in 'authorization' is not this server's; " + kHowTo};
  }
  return grpc::Status::OK;
}

using Service = v1::ReachSim::Service;

grpc::Status TokenGuard::GetSpec(grpc::ServerContext* ctx, const v1::GetSpecRequest* req,
                                 v1::Spec* resp) {
  return forward("GetSpec", &Service::GetSpec, ctx, req, resp);
}
grpc::Status TokenGuard::CreateSession(grpc::ServerContext* ctx,
                                       const v1::CreateSessionRequest* req,
                                       v1::CreateSessionResponse* resp) {
  return forward("CreateSession", &Service::CreateSession, ctx, req, resp);
}
grpc::Status TokenGuard::CloseSession(grpc::ServerContext* ctx, const v1::CloseSessionRequest* req,
                                      v1::CloseSessionResponse* resp) {
  return forward("CloseSession", &Service::CloseSession, ctx, req, resp);
}
grpc::Status TokenGuard::Reset(grpc::ServerContext* ctx, const v1::ResetRequest* req,
                               v1::ResetResponse* resp) {
  return forward("Reset", &Service::Reset, ctx, req, resp);
}
grpc::Status TokenGuard::Execute(grpc::ServerContext* ctx, const v1::ExecuteRequest* req,
                                 v1::ExecuteResponse* resp) {
  return forward("Execute", &Service::Execute, ctx, req, resp);
}
grpc::Status TokenGuard::Observe(grpc::ServerContext* ctx, const v1::ObserveRequest* req,
                                 v1::ObserveResponse* resp) {
  return forward("Observe", &Service::Observe, ctx, req, resp);
}
grpc::Status TokenGuard::Camera(grpc::ServerContext* ctx, const v1::CameraRequest* req,
                                v1::CameraResponse* resp) {
  return forward("Camera", &Service::Camera, ctx, req, resp);
}
grpc::Status TokenGuard::BatchStep(grpc::ServerContext* ctx, const v1::BatchStepRequest* req,
                                   v1::BatchStepResponse* resp) {
  return forward("BatchStep", &Service::BatchStep, ctx, req, resp);
}

}  // namespace reach::service
