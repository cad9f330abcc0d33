// reach-server: the command line front end of reach::service::Server.
#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include "reach/common/rpc_security.h"
#include "reach/service/server.h"
#include "reach/sim/scene_config.h"

namespace {

// --config FILE: a YAML map whose keys are the long option names; CLI11 gives the command
// line precedence over what it reads here.
class YamlConfig : public CLI::Config {
 public:
  std::string to_config(const CLI::App*, bool, bool, std::string) const override { return {}; }

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::stringstream text;
    text << input.rdbuf();
    YAML::Node root;
    try {
      root = YAML::Load(text.str());
    } catch (const YAML::Exception& e) {
      throw CLI::ConversionError("--config", std::string("YAML: ") + e.what());
    }
    std::vector<CLI::ConfigItem> items;
    if (root.IsNull()) return items;
    if (!root.IsMap()) throw CLI::ConversionError("--config", "the file must be a YAML map");
    for (const auto& kv : root) {
      if (!kv.second.IsScalar()) {
        throw CLI::ConversionError(
            "--config", "key " + kv.first.as<std::string>() + " must have a single value");
      }
      CLI::ConfigItem item;
      item.name = kv.first.as<std::string>();
      item.inputs = {kv.second.as<std::string>()};
      items.push_back(std::move(item));
    }
    return items;
  }
};

struct Cli {
  reach::service::ServerOptions server;
  std::string token_file;
  std::string log_level = "info";
};

void addOptions(CLI::App& app, Cli& cli) {
  auto& o = cli.server;
  app.add_option("--listen", o.listen, "HOST:PORT to listen on; port 0 picks a free port")
      ->capture_default_str();
  app.add_flag("--allow-remote", o.allow_remote,
               "allow a non-loopback --listen address (needs TLS, or --insecure)");
  app.add_flag("--insecure", o.insecure,
               "with --allow-remote: serve plaintext to the network (trusted networks only)");
  app.add_option("--tls-cert", o.tls_cert_file, "PEM server certificate (chain): turns TLS on")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-key", o.tls_key_file, "PEM private key of --tls-cert")
      ->check(CLI::ExistingFile);
  app.add_option("--tls-client-ca", o.tls_client_ca_file,
                 "PEM CA: require client certificates and verify them against it")
      ->check(CLI::ExistingFile);
  app.add_option("--token-file", cli.token_file,
                 "file holding the shared token every ReachSim call must send as "
                 "'authorization: Bearer <token>' (default: $REACH_TOKEN if set)")
      ->check(CLI::ExistingFile);
  app.add_option("--scene", o.scene_file, "scene YAML")
      ->default_str(reach::sim::defaultSceneFile());
  app.add_option("--robot", o.robot_urdf, "URDF that replaces the scene's robot");
  app.add_option("--max-sessions", o.max_sessions, "concurrent session limit")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--physics-rate", o.physics_rate_hz, "default physics rate, Hz (0: scene's)");
  app.add_option("--timeout", o.timeout_s,
                 "default simulated seconds per Execute before giving up on settling (0: scene's)");
  app.add_option("--threads", o.threads, "BatchStep worker threads (0: hardware concurrency)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  app.add_option("--renderer", o.renderer,
                 "camera frames: auto (OpenGL through EGL where it can be made, else the CPU), "
                 "opengl or cpu")
      ->check(CLI::IsMember({"auto", "opengl", "cpu"}));
  app.add_option("--idle-timeout", o.idle_timeout_s,
                 "seconds without a call after which a session expires (0: never)")
      ->capture_default_str();
  app.add_option("--log-level", cli.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.config_formatter(std::make_shared<YamlConfig>());
  app.set_config("--config", "",
                 "YAML file with the same keys as the long options "
                 "(e.g. max-sessions: 8); the command line wins");
  app.allow_config_extras(CLI::config_extras_mode::error);
}

// SIGINT/SIGTERM are blocked in every thread and taken by sigwait here, so the shutdown
// runs in an ordinary thread instead of a signal handler.
sigset_t shutdownSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reach-server: headless robot-arm reaching simulation over gRPC"};
  Cli cli;
  addOptions(app, cli);
  app.footer(
      "Security: plaintext is served on loopback only, unless --allow-remote --insecure. With "
      "--tls-cert/--tls-key the server speaks TLS; --tls-client-ca and a token (--token-file "
      "or REACH_TOKEN) admit only your clients. Health checks and reflection need no token. "
      "See docs/remote.md.");
  CLI11_PARSE(app, argc, argv);

  auto logger = spdlog::stderr_color_mt("reach-server");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(cli.log_level));

  const sigset_t signals = shutdownSignals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);  // before any thread exists

  std::unique_ptr<reach::service::Server> server;
  try {
    cli.server.token = reach::rpc::loadToken(cli.token_file);
    server = reach::service::Server::start(cli.server);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  std::printf("reach-server listening on %s:%d\n", server->host().c_str(), server->port());
  std::fflush(stdout);

  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    spdlog::info("signal {}: shutting down", sig);
    // gRPC waits until the deadline while clients keep idle connections open; calls still
    // running then are cancelled.
    server->shutdown(std::chrono::seconds(2));
  });
  server->wait();
  waiter.join();
  server.reset();
  spdlog::info("stopped");
  return 0;
}
