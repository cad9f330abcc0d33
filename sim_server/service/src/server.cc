#include "reach/service/server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>
#include <thread>

#include "reach/service/sim_service.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"

namespace reach::service {
namespace {

constexpr const char* kServiceName = "reach.v1.ReachSim";

struct HostPort {
  std::string host;
  int port = 0;
};

HostPort splitListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    throw std::runtime_error("--listen '" + listen + "' is not HOST:PORT (e.g. 127.0.0.1:50051)");
  }
  HostPort hp{listen.substr(0, colon), 0};
  try {
    std::size_t used = 0;
    hp.port = std::stoi(listen.substr(colon + 1), &used);
    if (used != listen.size() - colon - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::runtime_error("--listen '" + listen + "' has no numeric port");
  }
  if (hp.port < 0 || hp.port > 65535) {
    throw std::runtime_error("--listen port " + std::to_string(hp.port) + " is not in 0..65535");
  }
  return hp;
}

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
  if (!std::isfinite(o.idle_timeout_s) || o.idle_timeout_s < 0.0) {
    throw std::runtime_error("--idle-timeout must be a finite number of seconds >= 0");
  }
  ServiceConfig c;
  c.max_sessions = o.max_sessions;
  c.idle_timeout_s = o.idle_timeout_s;
  c.batch_threads = o.threads > 0
                        ? o.threads
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  c.max_batch_items = o.max_batch_items;
  return c;
}

}  // namespace

bool isLoopbackHost(std::string_view host) {
  return host == "localhost" || host == "[::1]" || host == "::1" || host.starts_with("127.");
}

struct Server::Impl {
  std::unique_ptr<SimService> service;
  std::unique_ptr<grpc::Server> server;
  std::string host;
  int port = 0;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() {
  if (impl_->server) impl_->server->Shutdown(std::chrono::system_clock::now());
}

std::unique_ptr<Server> Server::start(const ServerOptions& options) {
  const HostPort hp = splitListen(options.listen);
  if (!isLoopbackHost(hp.host) && !options.allow_remote) {
    throw std::runtime_error("--listen " + options.listen +
                             " is not a loopback address; the server has no authentication yet, "
                             "so pass --allow-remote to expose it deliberately");
  }
  auto scene = loadScene(options);
  auto model = sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  auto impl = std::make_unique<Impl>();
  const ServiceConfig config = serviceConfig(options);
  impl->service = std::make_unique<SimService>(model, scene, config);

  grpc::EnableDefaultHealthCheckService(true);
  // Called explicitly: a static-library plugin's self-registration may be dropped by the linker.
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(impl->service.get());
  const auto max_bytes = static_cast<int>(impl->service->maxResponseBytes());
  builder.SetMaxSendMessageSize(max_bytes);
  builder.SetMaxReceiveMessageSize(max_bytes);
  impl->server = builder.BuildAndStart();
  if (!impl->server || port == 0) {
    throw std::runtime_error("cannot listen on " + options.listen +
                             " (address in use or not available here)");
  }
  auto* health = impl->server->GetHealthCheckService();
  health->SetServingStatus("", true);
  health->SetServingStatus(kServiceName, true);
  impl->host = hp.host;
  impl->port = port;
  spdlog::info("{} sessions max, {} batch threads, idle timeout {} s", config.max_sessions,
               config.batch_threads, config.idle_timeout_s);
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
