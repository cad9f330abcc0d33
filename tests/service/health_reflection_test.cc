// The standard gRPC health and reflection services that tools (grpcurl, load balancers,
// grpc_health_probe) rely on.
#include <gtest/gtest.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "shared_server.h"

namespace reach::testing {
namespace {

class StandardServicesTest : public SharedServerTest {};

TEST_F(StandardServicesTest, HealthIsServingForTheServerAndReachSim) {
  auto health = grpc::health::v1::Health::NewStub(client().channel());
  for (const char* service : {"", "reach.v1.ReachSim"}) {
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    const grpc::Status st = health->Check(Client::context().get(), req, &resp);
    ASSERT_TRUE(st.ok()) << "'" << service << "': " << st.error_message();
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  grpc::health::v1::HealthCheckRequest req;
  req.set_service("no.such.Service");
  grpc::health::v1::HealthCheckResponse resp;
  EXPECT_EQ(health->Check(Client::context().get(), req, &resp).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(StandardServicesTest, ReflectionListsReachSim) {
  namespace refl = grpc::reflection::v1alpha;
  auto stub = refl::ServerReflection::NewStub(client().channel());
  auto ctx = Client::context();
  auto stream = stub->ServerReflectionInfo(ctx.get());
  refl::ServerReflectionRequest req;
  req.set_list_services("");
  ASSERT_TRUE(stream->Write(req));
  refl::ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::vector<std::string> names;
  for (const auto& s : resp.list_services_response().service()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "reach.v1.ReachSim"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.health.v1.Health"), names.end());

  // The descriptors are served too, so a generic client can call the RPCs.
  refl::ServerReflectionRequest file_req;
  file_req.set_file_containing_symbol("reach.v1.ReachSim");
  ASSERT_TRUE(stream->Write(file_req));
  ASSERT_TRUE(stream->Read(&resp));
  EXPECT_GT(resp.file_descriptor_response().file_descriptor_proto_size(), 0);
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
}

}  // namespace
}  // namespace reach::testing
