#include "server_process.h"

#include <signal.h>

#include <chrono>
#include <stdexcept>

namespace reach::testing {
namespace {

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000.0));
}

}  // namespace

std::string defaultServerBinary() { return REACH_SERVER_BIN; }

ServerProcess::ServerProcess(std::vector<std::string> args, std::string binary,
                             std::vector<std::string> env) {
  args.insert(args.begin(), {"--listen", "127.0.0.1:0"});
  ChildProcess::Options options;
  options.extra_env = std::move(env);
  LocalReachServer server =
      startLocalReachServer(binary, args, std::chrono::seconds(60), std::move(options));
  child_ = std::move(server.process);
  address_ = server.address;
  port_ = server.port;
}

ServerProcess::~ServerProcess() {
  if (child_ && child_->running()) child_->kill();
}

pid_t ServerProcess::pid() const { return child_ ? child_->pid() : -1; }

bool ServerProcess::running() { return child_ && child_->running(); }

int ServerProcess::stop(int sig, double timeout_s) {
  if (!child_) return -1;
  if (const auto status = child_->exitStatus()) return *status;
  ::kill(child_->pid(), sig);
  return child_->wait(ms(timeout_s)).value_or(-1);
}

int ServerProcess::runToExit(std::vector<std::string> args, std::string binary, double timeout_s) {
  auto child = ChildProcess::start(binary, args);
  if (const auto status = child->wait(ms(timeout_s))) return *status;
  child->kill();
  return -1;
}

}  // namespace reach::testing
