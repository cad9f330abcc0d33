#pragma once
// reach-web: the page, its JSON API and live updates (web/API.md) over cpp-httplib. A gRPC
// client of one reach-server like any other; reads the runs folder that reach-agent writes.
#include <memory>
#include <string>

#include "reach/common/rpc_security.h"

namespace reach::web {

struct WebOptions {
  std::string listen = "127.0.0.1:8080";  // port 0: any free port (WebServer::port)
  std::string runs_dir = "runs";
  std::string server = "127.0.0.1:50051";  // reach-server
  rpc::ClientSecurity server_security;     // TLS and token towards reach-server
  // The page's files: web/static, web/node_modules, robots/, rl_client/experiments/.
  std::string source_root;
  std::string reach_agent;  // the executable that trains and evaluates
  // Like reach-server: loopback only unless allow_remote, which needs a token and TLS (or
  // insecure for plaintext on a trusted network).
  bool allow_remote = false;
  bool insecure = false;
  std::string token_file;
  std::string tls_cert_file, tls_key_file;
  int threads = 64;  // each live-update connection holds one
};

class WebServer {
 public:
  // Binds and starts serving on a background thread; throws std::runtime_error with what to
  // fix (an unsafe listen address, missing files, a port in use).
  static std::unique_ptr<WebServer> start(const WebOptions& options);
  ~WebServer();  // stops serving; the trainers it started checkpoint and exit
  int port() const;
  std::string url() const;
  void stop();

 private:
  struct Impl;
  explicit WebServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach::web
