#pragma once
// A gRPC client of one reach-server for the integration tests: its own channel, sized for
// the largest camera reply, and helpers that throw on a failed call so that happy-path
// steps stay one line each.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "reach/v1/reach.grpc.pb.h"

namespace reach::testing {

class Client {
 public:
  explicit Client(const std::string& address);

  v1::ReachSim::Stub& stub() { return *stub_; }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

  v1::Spec spec();
  std::string create(std::uint64_t seed, const v1::SessionOptions& options = {});
  void close(const std::string& id);
  v1::Observation reset(const std::string& id);
  v1::Observation resetAt(const std::string& id, double x, double y);
  v1::StepResult execute(const std::string& id, const std::vector<double>& targets,
                         v1::TargetKind kind = v1::TARGET_KIND_ABSOLUTE);
  v1::Observation observe(const std::string& id);

  static std::unique_ptr<grpc::ClientContext> context(double timeout_s = 30.0);

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::ReachSim::Stub> stub_;
};

// Throws with the RPC name, code and message unless st is OK.
void require(const char* rpc, const grpc::Status& st);

}  // namespace reach::testing
