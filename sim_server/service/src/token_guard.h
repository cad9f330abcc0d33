#pragma once
// Token authentication for the ReachSim service: wraps the real service and lets a call
// through only with metadata "authorization: Bearer <token>". A server interceptor cannot
// reject a call in gRPC 1.51 and an AuthMetadataProcessor runs only on TLS connections,
// while the token must also guard plaintext loopback servers; hence a wrapping service.
#include <string>
#include <string_view>

#include "reach/v1/reach.grpc.pb.h"

namespace reach::service {

// Every RPC of the wrapped service is overridden here; an RPC added to the proto but not
// to this class answers UNIMPLEMENTED, never unauthenticated.
class TokenGuard final : public v1::ReachSim::Service {
 public:
  TokenGuard(v1::ReachSim::Service& inner, std::string_view token);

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

 private:
  grpc::Status check(const grpc::ServerContext* ctx, const char* rpc) const;
  template <class Req, class Resp>
  grpc::Status forward(const char* rpc,
                       grpc::Status (v1::ReachSim::Service::*method)(grpc::ServerContext*,
                                                                     const Req*, Resp*),
                       grpc::ServerContext* ctx, const Req* req, Resp* resp) {
    if (auto st = check(ctx, rpc); !st.ok()) return st;
    return (inner_.*method)(ctx, req, resp);
  }

  v1::ReachSim::Service& inner_;
  std::string expected_;  // the whole header value, "Bearer <token>"
};

}  // namespace reach::service
