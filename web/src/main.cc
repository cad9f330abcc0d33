// reach-web: watch and steer Reach experiments in the browser (web/README.md).
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "reach/web/web_server.h"

namespace fs = std::filesystem;

namespace {

// The reach-agent beside this executable (build/bin, or /usr/local/bin in the image).
std::string siblingExecutable(const char* name) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && fs::exists(self.parent_path() / name)) return (self.parent_path() / name).string();
  return name;  // from PATH
}

}  // namespace

int main(int argc, char** argv) {
  reach::web::WebOptions o;
  o.source_root = REACH_SOURCE_ROOT;
  o.reach_agent = siblingExecutable("reach-agent");
  CLI::App app{"reach-web: the runs, the arm and the controls of Reach in the browser"};
  app.add_option("--listen", o.listen, "HOST:PORT to serve on (port 0: any free one)")
      ->capture_default_str();
  app.add_option("--runs", o.runs_dir, "the runs folder that reach-agent train --out writes")
      ->capture_default_str();
  app.add_option("--server", o.server, "reach-server address")->capture_default_str();
  app.add_option("--source-root", o.source_root,
                 "folder with web/static, web/node_modules, robots and rl_client/experiments")
      ->capture_default_str();
  app.add_option("--reach-agent", o.reach_agent, "the reach-agent executable")
      ->capture_default_str();
  app.add_flag("--allow-remote", o.allow_remote,
               "allow a non-loopback --listen address (needs --token-file and TLS, or --insecure)");
  app.add_flag("--insecure", o.insecure, "with --allow-remote: plaintext (trusted networks only)");
  app.add_option("--token-file", o.token_file, "token the page's requests must carry");
  app.add_option("--tls-cert", o.tls_cert_file, "PEM certificate for HTTPS");
  app.add_option("--tls-key", o.tls_key_file, "PEM private key of --tls-cert");
  app.add_option("--threads", o.threads, "HTTP threads (each live-update connection holds one)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  // The signals are waited for, not handled: sigwait below.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  try {
    auto server = reach::web::WebServer::start(o);
    std::printf("reach-web: serving %s (runs %s, reach-server %s)\n", server->url().c_str(),
                fs::absolute(o.runs_dir).c_str(), o.server.c_str());
    std::fflush(stdout);
    int sig = 0;
    sigwait(&stop_signals, &sig);
    std::printf("reach-web: stopping\n");
    server->stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "reach-web: %s\n", e.what());
    return 1;
  }
  return 0;
}
