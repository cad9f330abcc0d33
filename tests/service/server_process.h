#pragma once
// Starts a real reach-server binary as a child process on a free loopback port and stops
// it again; integration tests of every layer above the service use it.
#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "reach/common/child_process.h"

namespace reach::testing {

// The reach-server built with this tree (REACH_SERVER_BIN at compile time).
std::string defaultServerBinary();

class ServerProcess {
 public:
  // Starts `binary --listen 127.0.0.1:0 args...` and waits (up to 60 s) for its
  // "reach-server listening on HOST:PORT" line. Throws std::runtime_error on failure.
  // env: extra "KEY=VALUE" entries on top of this process's environment.
  explicit ServerProcess(std::vector<std::string> args = {},
                         std::string binary = defaultServerBinary(),
                         std::vector<std::string> env = {});
  ~ServerProcess();  // SIGKILL if still running
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  const std::string& address() const { return address_; }  // "127.0.0.1:PORT"
  int port() const { return port_; }
  pid_t pid() const;
  bool running();
  // Sends sig and waits up to timeout_s for the exit; returns the exit status
  // (128 + signal if killed by a signal, -1 if it did not exit in time).
  int stop(int sig, double timeout_s = 10.0);

  // Runs `binary args...` (no --listen added) to completion and returns its exit status;
  // for command lines that must be refused.
  static int runToExit(std::vector<std::string> args, std::string binary = defaultServerBinary(),
                       double timeout_s = 30.0);

 private:
  std::unique_ptr<ChildProcess> child_;  // its reader thread keeps the stdout pipe drained
  std::string address_;
  int port_ = 0;
};

}  // namespace reach::testing
