#include "reach/service/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>
#include <thread>

#include "reach/common/rpc_security.h"
#include "reach/common/rpc_settings.h"
#include "reach/service/sim_service.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "token_guard.h"

namespace reach::service {
namespace {

constexpr const char* kServiceName = "reach.v1.ReachSim";

std::shared_ptr<const sim::SceneConfig> loadScene(const ServerOptions& o) {
  auto scene = std::make_shared<sim::SceneConfig>(
      *sim::loadSceneConfig(o.scene_file.empty() ? sim::defaultSceneFile() : o.scene_file));
  if (!o.robot_urdf.empty()) scene->robot_urdf = o.robot_urdf;
  auto& p = scene->physics;
  if (o.physics_rate_hz != 0.0) {
    if (!(o.physics_rate_hz >= p.min_rate_hz && o.physics_rate_hz <= p.max_rate_hz)) {
      throw std::runtime_error("--physics-rate " + std::to_string(o.physics_rate_hz) +
                               " is outside [" + std::to_string(p.min_rate_hz) + ", " +
                               std::to_string(p.max_rate_hz) + "] Hz");
    }
    p.rate_hz = o.physics_rate_hz;
  }
  if (o.timeout_s != 0.0) {
    if (!(o.timeout_s > 0.0 && o.timeout_s <= p.max_timeout_s)) {
      throw std::runtime_error("--timeout " + std::to_string(o.timeout_s) + " is outside (0, " +
                               std::to_string(p.max_timeout_s) + "] s");
    }
    p.timeout_s = o.timeout_s;
  }
  return scene;
}

ServiceConfig serviceConfig(const ServerOptions& o) {
  if (o.max_sessions == 0) throw std::runtime_error("--max-sessions must be at least 1");
  if (o.threads < 0) throw std::runtime_error("--threads must be 0 (all cores) or more");
  // The bound keeps the timeout's milliseconds within a long long (1e300 s was undefined).
  if (!std::isfinite(o.idle_timeout_s) || o.idle_timeout_s < 0.0 || o.idle_timeout_s > 1e9) {
    throw std::runtime_error("--idle-timeout must be a number of seconds in [0, 1e9]");
  }
  ServiceConfig c;
  c.max_sessions = o.max_sessions;
  c.idle_timeout_s = o.idle_timeout_s;
  c.batch_threads = o.threads > 0
                        ? o.threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  c.max_batch_items = o.max_batch_items;
  if (o.renderer == "auto") {
    c.renderer = render::Renderer::Backend::kAuto;
  } else if (o.renderer == "opengl") {
    c.renderer = render::Renderer::Backend::kOpenGl;
  } else if (o.renderer == "cpu") {
    c.renderer = render::Renderer::Backend::kCpu;
  } else {
    throw std::runtime_error("--renderer '" + o.renderer + "': use auto, opengl or cpu");
  }
  return c;
}

bool tlsEnabled(const ServerOptions& o) { return !o.tls_cert_file.empty(); }

// Plaintext only on loopback unless the operator says --insecure; TLS options complete.
void checkSecurity(const ServerOptions& o, bool loopback) {
  if (o.tls_cert_file.empty() != o.tls_key_file.empty()) {
    throw std::runtime_error("--tls-cert and --tls-key go together (certificate and its key)");
  }
  if (!o.tls_client_ca_file.empty() && !tlsEnabled(o)) {
    throw std::runtime_error("--tls-client-ca needs TLS: give --tls-cert and --tls-key too");
  }
  if (o.insecure && tlsEnabled(o)) {
    throw std::runtime_error("--insecure contradicts --tls-cert: choose TLS or plaintext");
  }
  if (!o.token.empty()) rpc::checkToken(o.token, "the server token");
  if (loopback) return;
  if (!o.allow_remote) {
    throw std::runtime_error("--listen " + o.listen +
                             " is not a loopback address; pass --allow-remote to expose the "
                             "server deliberately (with TLS, see docs/remote.md)");
  }
  if (!tlsEnabled(o) && !o.insecure) {
    throw std::runtime_error(
        "--allow-remote without TLS would serve plaintext to the network: give --tls-cert and "
        "--tls-key (and --tls-client-ca and/or --token-file to admit only your clients; see "
        "docs/remote.md), or --insecure if the network is trusted");
  }
  if (o.insecure) {
    spdlog::warn("--insecure: plaintext on {}; anyone on the network can read the traffic{}",
                 o.listen, o.token.empty() ? " and use the server" : ", including the token");
  } else if (o.tls_client_ca_file.empty() && o.token.empty()) {
    spdlog::warn("TLS without --tls-client-ca or a token: any client that reaches {} can use it",
                 o.listen);
  }
}

std::shared_ptr<grpc::ServerCredentials> credentials(const ServerOptions& o) {
  if (!tlsEnabled(o)) return grpc::InsecureServerCredentials();
  const bool verify_clients = !o.tls_client_ca_file.empty();
  grpc::SslServerCredentialsOptions ssl(
      verify_clients ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                     : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  ssl.pem_key_cert_pairs.push_back({rpc::readSecretFile(o.tls_key_file, "--tls-key"),
                                    rpc::readSecretFile(o.tls_cert_file, "--tls-cert")});
  if (verify_clients)
    ssl.pem_root_certs = rpc::readSecretFile(o.tls_client_ca_file, "--tls-client-ca");
  return grpc::SslServerCredentials(ssl);
}

// Shared with the clients (rpc_settings.h): limits they accept and keepalive they send.
void applyTransportSettings(grpc::ServerBuilder& builder, std::size_t max_response_bytes) {
  builder.SetMaxSendMessageSize(static_cast<int>(max_response_bytes));
  builder.SetMaxReceiveMessageSize(static_cast<int>(rpc::kMaxRequestBytes));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS,
                             rpc::kKeepalivePermitWithoutCalls ? 1 : 0);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             rpc::kMinRecvPingIntervalWithoutDataMs);
}

}  // namespace

struct Server::Impl {
  std::unique_ptr<SimService> service;
  std::unique_ptr<TokenGuard> guard;  // in front of service when a token is set
  std::unique_ptr<grpc::Server> server;
  std::string host;
  int port = 0;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() {
  if (impl_->server) impl_->server->Shutdown(std::chrono::system_clock::now());
}

std::unique_ptr<Server> Server::start(const ServerOptions& options) {
  const rpc::HostPort hp = rpc::splitListen(options.listen);
  checkSecurity(options, rpc::isLoopbackHost(hp.host));
  auto scene = loadScene(options);
  auto model = sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  auto impl = std::make_unique<Impl>();
  const ServiceConfig config = serviceConfig(options);
  impl->service = std::make_unique<SimService>(model, scene, config);
  const std::size_t max_response = impl->service->maxResponseBytes();
  if (max_response > rpc::kMaxResponseBytes) {
    throw std::runtime_error("the scene permits camera frames up to " +
                             std::to_string(scene->max_camera_width) + "x" +
                             std::to_string(scene->max_camera_height) +
                             ", larger than clients accept; lower camera.max_width/max_height to " +
                             std::to_string(rpc::kMaxFrameSide) + " or less");
  }

  grpc::EnableDefaultHealthCheckService(true);
  // Called explicitly: a static-library plugin's self-registration may be dropped by the linker.
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, credentials(options), &port);
  // gRPC sets SO_REUSEPORT by default: a second server on a taken port would start without a
  // word and share the port, the kernel spreading connections (and sessions) over both, and
  // two servers picking port 0 at once could land on one port (grpc/grpc#10755).
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  if (!options.token.empty()) {
    impl->guard = std::make_unique<TokenGuard>(*impl->service, options.token);
    builder.RegisterService(impl->guard.get());
  } else {
    builder.RegisterService(impl->service.get());
  }
  applyTransportSettings(builder, max_response);
  impl->server = builder.BuildAndStart();
  if (!impl->server || port == 0) {
    throw std::runtime_error("cannot listen on " + options.listen +
                             (tlsEnabled(options)
                                  ? " (address in use, or --tls-cert/--tls-key are not a valid "
                                    "PEM certificate and matching key)"
                                  : " (address in use or not available here)"));
  }
  auto* health = impl->server->GetHealthCheckService();
  health->SetServingStatus("", true);
  health->SetServingStatus(kServiceName, true);
  impl->host = hp.host;
  impl->port = port;
  spdlog::info("{} sessions max, {} batch threads, idle timeout {} s", config.max_sessions,
               config.batch_threads, config.idle_timeout_s);
  spdlog::info("transport: {}{}, {}", tlsEnabled(options) ? "TLS" : "plaintext",
               options.tls_client_ca_file.empty() ? "" : " with verified client certificates",
               options.token.empty() ? "no token" : "token required");
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

const std::string& Server::host() const { return impl_->host; }
int Server::port() const { return impl_->port; }

void Server::shutdown(std::chrono::milliseconds grace) {
  auto* health = impl_->server->GetHealthCheckService();
  health->SetServingStatus(false);
  impl_->server->Shutdown(std::chrono::system_clock::now() + grace);
}

void Server::wait() { impl_->server->Wait(); }

}  // namespace reach::service
