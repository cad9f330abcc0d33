#include "test_client.h"

#include "reach/common/rpc_channel.h"

namespace reach::testing {

void require(const char* rpc, const grpc::Status& st) {
  if (!st.ok()) {
    throw std::runtime_error(std::string(rpc) + " failed with code " +
                             std::to_string(st.error_code()) + ": " + st.error_message());
  }
}

Client::Client(const std::string& address) {
  // The clients' shared limits and keepalive (reach/common/rpc_settings.h), plaintext.
  channel_ = rpc::makeChannel(address, {});
  stub_ = v1::ReachSim::NewStub(channel_);
}

std::unique_ptr<grpc::ClientContext> Client::context(double timeout_s) {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)));
  return ctx;
}

v1::Spec Client::spec() {
  v1::Spec spec;
  require("GetSpec", stub_->GetSpec(context().get(), {}, &spec));
  return spec;
}

std::string Client::create(std::uint64_t seed, const v1::SessionOptions& options) {
  v1::CreateSessionRequest req;
  req.set_seed(seed);
  *req.mutable_options() = options;
  v1::CreateSessionResponse resp;
  require("CreateSession", stub_->CreateSession(context().get(), req, &resp));
  return resp.session_id();
}

void Client::close(const std::string& id) {
  v1::CloseSessionRequest req;
  req.set_session_id(id);
  v1::CloseSessionResponse resp;
  require("CloseSession", stub_->CloseSession(context().get(), req, &resp));
}

v1::Observation Client::reset(const std::string& id) {
  v1::ResetRequest req;
  req.set_session_id(id);
  v1::ResetResponse resp;
  require("Reset", stub_->Reset(context().get(), req, &resp));
  return resp.observation();
}

v1::Observation Client::resetAt(const std::string& id, double x, double y) {
  v1::ResetRequest req;
  req.set_session_id(id);
  req.set_target_mode(v1::TARGET_MODE_EXPLICIT);
  req.mutable_target()->set_x(x);
  req.mutable_target()->set_y(y);
  v1::ResetResponse resp;
  require("Reset", stub_->Reset(context().get(), req, &resp));
  return resp.observation();
}

v1::StepResult Client::execute(const std::string& id, const std::vector<double>& targets,
                               v1::TargetKind kind) {
  v1::ExecuteRequest req;
  req.set_session_id(id);
  for (double t : targets) req.add_joint_targets(t);
  req.set_kind(kind);
  v1::ExecuteResponse resp;
  require("Execute", stub_->Execute(context().get(), req, &resp));
  return resp.result();
}

v1::Observation Client::observe(const std::string& id) {
  v1::ObserveRequest req;
  req.set_session_id(id);
  v1::ObserveResponse resp;
  require("Observe", stub_->Observe(context().get(), req, &resp));
  return resp.observation();
}

}  // namespace reach::testing
