#pragma once
// A child process in its own process group with its stdout read line by line on a
// background thread (so the pipe never fills): used to run a local reach-server next to the
// trainer and in integration tests. When the child is stopped or found dead, whatever is
// left in its process group is killed too, so nothing it started is left behind.
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace reach {

class ChildProcess {
 public:
  struct Options {
    // Called on the reader thread for every stdout line (without the newline).
    std::function<void(std::string_view)> on_line;
    // Also send the child's stderr through the pipe (default: the child inherits ours).
    bool capture_stderr = false;
    // The child gets SIGKILL when the parent dies, so a crashed trainer does not leave a
    // server behind (Linux PR_SET_PDEATHSIG). Linux ties this to the THREAD that started
    // the child: only set it when that thread lives as long as the process (e.g. main).
    bool kill_with_parent = false;
    // Extra "KEY=VALUE" entries on top of this process's environment.
    std::vector<std::string> extra_env;
    // Recorded lines kept for output(); older ones are dropped.
    std::size_t max_recorded_lines = 2000;
  };

  // Starts `executable args...`; a name without '/' is searched in PATH. Throws
  // std::runtime_error when it cannot be started.
  static std::unique_ptr<ChildProcess> start(const std::string& executable,
                                             const std::vector<std::string>& args, Options options);
  static std::unique_ptr<ChildProcess> start(const std::string& executable,
                                             const std::vector<std::string>& args) {
    return start(executable, args, Options{});
  }

  ~ChildProcess();  // terminate() with a short grace period if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }

  // The next line (after the one a previous call returned) that starts with prefix;
  // nullopt on timeout or when stdout closed without one.
  std::optional<std::string> waitForLine(std::string_view prefix,
                                         std::chrono::milliseconds timeout);
  // The recorded stdout lines so far (the last max_recorded_lines); once an exit was seen
  // (wait, exitStatus, running, terminate, kill), all of them.
  std::vector<std::string> output() const;

  bool running();
  // Exit status once it exited: the exit code, or 128 + signal number if a signal ended
  // it. nullopt while it runs.
  std::optional<int> exitStatus();
  // Waits for the exit up to timeout; the exit status or nullopt if it still runs.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  // SIGTERM to the group, SIGKILL after grace; returns the exit status.
  int terminate(std::chrono::milliseconds grace = std::chrono::seconds(3));
  // SIGKILL to the group (a simulated crash); returns the exit status.
  int kill();

 private:
  ChildProcess(pid_t pid, int fd, Options options);
  void readLoop();
  bool reapIfExited(bool block);

  pid_t pid_;
  int fd_;
  Options options_;
  std::optional<int> exit_status_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::string> lines_;
  std::size_t first_line_index_ = 0;  // index of lines_.front() since the start
  std::size_t next_match_index_ = 0;
  bool eof_ = false;
  bool stop_reader_ = false;
  std::thread reader_;
};

// Where a reach-server binary is: next to the running executable, then $REACH_SERVER_BIN,
// then PATH. nullopt if none.
std::optional<std::string> locateReachServer();

struct LocalReachServer {
  std::unique_ptr<ChildProcess> process;
  std::string address;  // "127.0.0.1:PORT"
  int port = 0;
};

// Starts `binary [--listen 127.0.0.1:0] extra_args...` (--listen is only added when
// extra_args has none) and waits for its "reach-server listening on HOST:PORT" line. An
// empty binary means locateReachServer(). Throws std::runtime_error with the server's output
// when it does not come up within timeout.
LocalReachServer startLocalReachServer(const std::string& binary,
                                       const std::vector<std::string>& extra_args,
                                       std::chrono::milliseconds timeout,
                                       ChildProcess::Options options = {});

}  // namespace reach
