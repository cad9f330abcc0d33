// TLS, client certificates and the shared token against the real reach-server binary, with
// a throwaway CA made by the openssl command line; and the rule that plaintext stays on
// loopback unless --insecure says otherwise.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grpc/health/v1/health.grpc.pb.h"
#include "reach/common/child_process.h"
#include "reach/common/rpc_channel.h"
#include "server_process.h"
#include "test_certs.h"
#include "test_client.h"
#include "token_guard.h"

namespace reach::testing {
namespace {

using namespace std::chrono_literals;

const std::string kToken = "0123456789abcdef0123456789abcdef";

class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!opensslAvailable()) return;
    certs_ = std::make_unique<TestCerts>();
    token_file_ = certs_->write("token", kToken + "\n");  // the newline is trimmed
  }
  static void TearDownTestSuite() { certs_.reset(); }
  void SetUp() override {
    if (!certs_) GTEST_SKIP() << "no openssl command line tool (scripts/install-deps.sh)";
  }

  static std::vector<std::string> tlsArgs() {
    return {"--tls-cert", certs_->server_cert, "--tls-key", certs_->server_key};
  }
  rpc::ClientSecurity withCa() const {
    rpc::ClientSecurity s;
    s.tls_ca_file = certs_->ca;
    return s;
  }
  rpc::ClientSecurity withClientCert() const {
    auto s = withCa();
    s.tls_cert_file = certs_->client_cert;
    s.tls_key_file = certs_->client_key;
    return s;
  }

  static inline std::unique_ptr<TestCerts> certs_;
  static inline std::string token_file_;
};

std::unique_ptr<grpc::ClientContext> contextWith(const rpc::ClientSecurity& s) {
  auto ctx = Client::context(5.0);
  rpc::authorize(*ctx, s);
  return ctx;
}

grpc::Status getSpec(const std::string& address, const rpc::ClientSecurity& s) {
  auto stub = v1::ReachSim::NewStub(rpc::makeChannel(address, s));
  v1::Spec spec;
  return stub->GetSpec(contextWith(s).get(), {}, &spec);
}

TEST_F(SecurityTest, TlsClientWithTheCaConnects) {
  ServerProcess server(tlsArgs());
  const grpc::Status ok = getSpec(server.address(), withCa());
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  auto renamed = withCa();
  renamed.tls_server_name = "reach.test";  // another name in the certificate
  EXPECT_TRUE(getSpec(server.address(), renamed).ok());
  renamed.tls_server_name = "not-in-the-certificate.test";
  EXPECT_EQ(getSpec(server.address(), renamed).error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(SecurityTest, PlaintextOrForeignCaClientsFailOnATlsServer) {
  ServerProcess server(tlsArgs());
  EXPECT_EQ(getSpec(server.address(), {}).error_code(), grpc::StatusCode::UNAVAILABLE);
  rpc::ClientSecurity foreign;
  foreign.tls_ca_file = certs_->other_ca;
  EXPECT_EQ(getSpec(server.address(), foreign).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(getSpec(server.address(), withCa()).ok());  // the server is fine all along
}

TEST_F(SecurityTest, ClientCaRequiresAVerifiedClientCertificate) {
  auto args = tlsArgs();
  args.insert(args.end(), {"--tls-client-ca", certs_->ca});
  ServerProcess server(args);
  EXPECT_EQ(getSpec(server.address(), withCa()).error_code(), grpc::StatusCode::UNAVAILABLE);
  const grpc::Status ok = getSpec(server.address(), withClientCert());
  EXPECT_TRUE(ok.ok()) << ok.error_message();
  auto stranger = withCa();  // a client certificate from a CA the server does not trust
  stranger.tls_cert_file = certs_->foreign_client_cert;
  stranger.tls_key_file = certs_->foreign_client_key;
  EXPECT_EQ(getSpec(server.address(), stranger).error_code(), grpc::StatusCode::UNAVAILABLE);
  auto server_use = withCa();  // signed by the CA, but for serverAuth only
  server_use.tls_cert_file = certs_->server_cert;
  server_use.tls_key_file = certs_->server_key;
  EXPECT_EQ(getSpec(server.address(), server_use).error_code(), grpc::StatusCode::UNAVAILABLE);
}

// One call of each kind, with the given credentials on the context.
struct Calls {
  v1::ReachSim::Stub& stub;
  std::string session;

  std::vector<std::pair<std::string, std::function<grpc::Status(grpc::ClientContext*)>>> all() {
    return {
        {"GetSpec",
         [this](auto* ctx) {
           v1::Spec r;
           return stub.GetSpec(ctx, {}, &r);
         }},
        {"Reset",
         [this](auto* ctx) {
           v1::ResetRequest q;
           q.set_session_id(session);
           v1::ResetResponse r;
           return stub.Reset(ctx, q, &r);
         }},
        {"BatchStep",
         [this](auto* ctx) {
           v1::BatchStepRequest q;
           auto* item = q.add_items();
           item->set_session_id(session);
           item->set_reset(true);
           item->set_execute(true);
           for (int j = 0; j < 6; ++j) item->mutable_execute_request()->add_joint_targets(0.1);
           v1::BatchStepResponse r;
           return stub.BatchStep(ctx, q, &r);
         }},
        {"Observe",
         [this](auto* ctx) {
           v1::ObserveRequest q;
           q.set_session_id(session);
           v1::ObserveResponse r;
           return stub.Observe(ctx, q, &r);
         }},
    };
  }
};

void expectTokenEnforced(const std::string& address, const rpc::ClientSecurity& right) {
  auto channel = rpc::makeChannel(address, right);
  auto stub = v1::ReachSim::NewStub(channel);
  auto wrong = right;
  wrong.token = "fedcba9876543210fedcba9876543210";
  auto missing = right;
  missing.token.clear();

  v1::CreateSessionRequest create;
  create.set_seed(1);
  v1::CreateSessionResponse created;
  EXPECT_EQ(stub->CreateSession(contextWith(missing).get(), create, &created).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  require("CreateSession", stub->CreateSession(contextWith(right).get(), create, &created));

  Calls calls{*stub, created.session_id()};
  for (auto& [name, call] : calls.all()) {
    const grpc::Status no_token = call(contextWith(missing).get());
    EXPECT_EQ(no_token.error_code(), grpc::StatusCode::UNAUTHENTICATED) << name;
    EXPECT_NE(no_token.error_message().find("authorization: Bearer"), std::string::npos)
        << name << ": " << no_token.error_message();
    EXPECT_EQ(call(contextWith(wrong).get()).error_code(), grpc::StatusCode::UNAUTHENTICATED)
        << name;
    const grpc::Status ok = call(contextWith(right).get());
    EXPECT_TRUE(ok.ok()) << name << ": " << ok.error_message();
  }
  // Probes need no token.
  auto health = grpc::health::v1::Health::NewStub(channel);
  grpc::health::v1::HealthCheckResponse serving;
  ASSERT_TRUE(health->Check(Client::context(5.0).get(), {}, &serving).ok());
  EXPECT_EQ(serving.status(), grpc::health::v1::HealthCheckResponse::SERVING);

  v1::CloseSessionRequest close;
  close.set_session_id(created.session_id());
  v1::CloseSessionResponse closed;
  EXPECT_EQ(stub->CloseSession(contextWith(wrong).get(), close, &closed).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(stub->CloseSession(contextWith(right).get(), close, &closed).ok());
}

TEST_F(SecurityTest, TokenFileIsCheckedOnEveryReachSimCall) {
  ServerProcess server({"--token-file", token_file_});
  rpc::ClientSecurity right;
  right.token = kToken;
  expectTokenEnforced(server.address(), right);
}

TEST_F(SecurityTest, TokenFromTheEnvironmentOverTlsWithClientCertificates) {
  auto args = tlsArgs();
  args.insert(args.end(), {"--tls-client-ca", certs_->ca});
  ServerProcess server(args, defaultServerBinary(), {"REACH_TOKEN=" + kToken});
  auto right = withClientCert();
  right.token = kToken;
  expectTokenEnforced(server.address(), right);
}

TEST_F(SecurityTest, YamlConfigSetsTlsAndToken) {
  const std::string config = certs_->write(
      "server.yaml", "tls-cert: " + certs_->server_cert + "\ntls-key: " + certs_->server_key +
                         "\ntoken-file: " + token_file_ + "\n");
  ServerProcess server({"--config", config});
  EXPECT_EQ(getSpec(server.address(), {}).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(getSpec(server.address(), withCa()).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  auto right = withCa();
  right.token = kToken;
  EXPECT_TRUE(getSpec(server.address(), right).ok());
}

// Exit status and output of a reach-server run that must be refused.
std::pair<int, std::string> refused(const std::vector<std::string>& args) {
  ChildProcess::Options options;
  options.capture_stderr = true;
  auto child = ChildProcess::start(defaultServerBinary(), args, options);
  const int status = child->wait(30s).value_or(-1);
  std::string output;
  for (const auto& line : child->output()) output += line + "\n";
  return {status, output};
}

TEST_F(SecurityTest, RemotePlaintextNeedsInsecure) {
  const auto [status, output] = refused({"--listen", "0.0.0.0:0", "--allow-remote"});
  EXPECT_NE(status, 0);
  EXPECT_NE(output.find("--allow-remote without TLS"), std::string::npos) << output;
  EXPECT_NE(output.find("--insecure"), std::string::npos) << output;

  LocalReachServer insecure = startLocalReachServer(
      defaultServerBinary(), {"--listen", "0.0.0.0:0", "--allow-remote", "--insecure"}, 30s);
  EXPECT_TRUE(getSpec(insecure.address, {}).ok());
  auto tls_args = tlsArgs();
  tls_args.insert(tls_args.end(), {"--listen", "0.0.0.0:0", "--allow-remote"});
  LocalReachServer tls = startLocalReachServer(defaultServerBinary(), tls_args, 30s);
  EXPECT_TRUE(getSpec(tls.address, withCa()).ok());
}

TEST_F(SecurityTest, RefusesIncompleteOrContradictorySettings) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--tls-cert", certs_->server_cert}, "go together"},
      {{"--tls-client-ca", certs_->ca}, "needs TLS"},
      {{"--tls-cert", certs_->server_cert, "--tls-key", certs_->server_key, "--insecure"},
       "contradicts"},
      {{"--tls-cert", certs_->server_cert, "--tls-key", certs_->client_key}, "matching key"},
      {{"--token-file", certs_->write("short-token", "abc\n")}, "at least 16"},
  };
  for (const auto& [args, message] : cases) {
    const auto [status, output] = refused(args);
    EXPECT_NE(status, 0) << args.front();
    EXPECT_NE(output.find(message), std::string::npos) << args.front() << ":\n" << output;
  }
}

TEST(TokenCompareTest, EqualOnlyForTheSameString) {
  using rpc::constantTimeEqual;
  EXPECT_TRUE(constantTimeEqual("Bearer abc", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual("Bearer abd", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual("xearer abc", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual("Bearer ab", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual("Bearer abcd", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual("", "Bearer abc"));
  EXPECT_FALSE(constantTimeEqual(std::string_view("Bearer abc\0", 11), "Bearer abc"));
}

}  // namespace
}  // namespace reach::testing
