#pragma once
// A running reach-server: loads the scene and robot, builds the gRPC server with the
// ReachSim, health and reflection services, and listens. Free of gRPC headers so that a
// front end (the executable, an in-process test) stays light.
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace reach::service {

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free one
  bool allow_remote = false;               // needed for a non-loopback host
  // Plaintext on a non-loopback host; without it allow_remote needs TLS.
  bool insecure = false;
  std::string tls_cert_file;       // PEM certificate chain; with tls_key_file: TLS
  std::string tls_key_file;        // PEM private key
  std::string tls_client_ca_file;  // PEM CA: clients must present a certificate it signed
  // Non-empty: every ReachSim call must carry "authorization: Bearer <token>" (the health
  // and reflection services stay open).
  std::string token;
  std::string scene_file;  // empty: reach::sim::defaultSceneFile()
  std::string robot_urdf;  // empty: the scene's robot
  std::size_t max_sessions = 64;
  double physics_rate_hz = 0.0;  // 0: the scene's default
  double timeout_s = 0.0;        // 0: the scene's default
  int threads = 0;               // batch pool; 0: hardware concurrency
  double idle_timeout_s = 600.0;
  std::size_t max_batch_items = 256;
  // Camera frames: auto (OpenGL through EGL where it can be made, else the CPU), opengl or cpu.
  std::string renderer = "auto";
};

class Server {
 public:
  // Throws std::runtime_error with what to fix (bad option, unreadable scene, port in use).
  static std::unique_ptr<Server> start(const ServerOptions& options);
  ~Server();

  const std::string& host() const;
  int port() const;
  // Stops accepting calls; calls in flight get until the deadline to finish.
  void shutdown(std::chrono::milliseconds grace);
  // Blocks until shutdown() has completed.
  void wait();

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach::service
