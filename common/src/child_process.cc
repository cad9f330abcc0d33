#include "reach/common/child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace reach {
namespace {

namespace fs = std::filesystem;

bool isExecutable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

// Resolved in the parent: the forked child may only make async-signal-safe calls, and a
// PATH search is not one.
std::optional<std::string> resolveExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return isExecutable(name) ? std::optional<std::string>(name) : std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::string_view rest = path ? path : "/usr/local/bin:/usr/bin:/bin";
  while (!rest.empty()) {
    const auto colon = rest.find(':');
    const std::string_view dir = rest.substr(0, colon);
    const fs::path candidate = fs::path(dir.empty() ? "." : std::string(dir)) / name;
    if (isExecutable(candidate)) return candidate.string();
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  return std::nullopt;
}

int statusFromWait(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

// Child side of fork(): async-signal-safe calls only.
[[noreturn]] void execChild(const char* path, char* const* argv, char* const* envp, int out_fd,
                            int err_pipe, bool capture_stderr, bool kill_with_parent,
                            pid_t parent) {
  ::setpgid(0, 0);
  if (kill_with_parent) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
  }
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);  // the parent may block SIGTERM for sigwait
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig : {SIGPIPE, SIGTERM, SIGINT}) ::sigaction(sig, &dfl, nullptr);
  if (::dup2(out_fd, STDOUT_FILENO) < 0) ::_exit(127);
  if (capture_stderr && ::dup2(out_fd, STDERR_FILENO) < 0) ::_exit(127);
  ::execve(path, argv, envp);
  const int e = errno;
  [[maybe_unused]] auto n = ::write(err_pipe, &e, sizeof e);
  ::_exit(127);
}

}  // namespace

std::unique_ptr<ChildProcess> ChildProcess::start(const std::string& executable,
                                                  const std::vector<std::string>& args,
                                                  Options options) {
  const auto path = resolveExecutable(executable);
  if (!path) throw std::runtime_error("ChildProcess: no executable " + executable);
  std::vector<std::string> argv_strings{executable};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  for (auto& e : options.extra_env) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("ChildProcess: pipe failed");
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    throw std::runtime_error("ChildProcess: pipe failed");
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    execChild(path->c_str(), argv.data(), envp.data(), out[1], err[1], options.capture_stderr,
              options.kill_with_parent, parent);
  }
  ::close(out[1]);
  ::close(err[1]);
  if (pid < 0) {
    ::close(out[0]);
    ::close(err[0]);
    throw std::runtime_error(std::string("ChildProcess: fork failed: ") + std::strerror(errno));
  }
  ::setpgid(pid, pid);  // also here, so killpg works even before the child ran
  int exec_errno = 0;
  ssize_t n;
  do {
    n = ::read(err[0], &exec_errno, sizeof exec_errno);
  } while (n < 0 && errno == EINTR);
  ::close(err[0]);
  if (n > 0) {
    int st = 0;
    ::waitpid(pid, &st, 0);
    ::close(out[0]);
    throw std::runtime_error("ChildProcess: exec " + *path + ": " + std::strerror(exec_errno));
  }
  return std::unique_ptr<ChildProcess>(new ChildProcess(pid, out[0], std::move(options)));
}

ChildProcess::ChildProcess(pid_t pid, int fd, Options options)
    : pid_(pid), fd_(fd), options_(std::move(options)) {
  reader_ = std::thread([this] { readLoop(); });
}

ChildProcess::~ChildProcess() {
  if (!exit_status_) terminate(std::chrono::seconds(2));
  {
    std::lock_guard lock(mu_);
    stop_reader_ = true;
  }
  reader_.join();
  ::close(fd_);
}

void ChildProcess::readLoop() {
  std::string partial;
  char buf[4096];
  for (;;) {
    {
      std::lock_guard lock(mu_);
      if (stop_reader_) break;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, 100);  // wakes up now and then to see stop_reader_
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;
    partial.append(buf, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl; (nl = partial.find('\n', start)) != std::string::npos; start = nl + 1) {
      std::string line = partial.substr(start, nl - start);
      if (options_.on_line) options_.on_line(line);
      std::lock_guard lock(mu_);
      lines_.push_back(std::move(line));
      while (lines_.size() > options_.max_recorded_lines) {
        lines_.pop_front();
        ++first_line_index_;
      }
    }
    partial.erase(0, start);
    cv_.notify_all();
  }
  std::lock_guard lock(mu_);
  if (!partial.empty()) lines_.push_back(partial);
  eof_ = true;
  cv_.notify_all();
}

std::optional<std::string> ChildProcess::waitForLine(std::string_view prefix,
                                                     std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock lock(mu_);
  for (;;) {
    next_match_index_ = std::max(next_match_index_, first_line_index_);
    for (; next_match_index_ < first_line_index_ + lines_.size(); ++next_match_index_) {
      const std::string& line = lines_[next_match_index_ - first_line_index_];
      if (line.starts_with(prefix)) {
        ++next_match_index_;
        return line;
      }
    }
    if (eof_) return std::nullopt;
    if (cv_.wait_until(lock, deadline) == std::cv_status::timeout &&
        next_match_index_ == first_line_index_ + lines_.size()) {
      return std::nullopt;
    }
  }
}

std::vector<std::string> ChildProcess::output() const {
  std::lock_guard lock(mu_);
  return {lines_.begin(), lines_.end()};
}

// Looks without reaping first (WNOWAIT): while the leader is an unreaped zombie its pid
// cannot be reused, so killing the rest of its group by that id is safe.
bool ChildProcess::reapIfExited(bool block) {
  if (exit_status_) return true;
  siginfo_t info{};
  const int flags = WEXITED | WNOWAIT | (block ? 0 : WNOHANG);
  if (::waitid(P_PID, static_cast<id_t>(pid_), &info, flags) != 0 || info.si_pid == 0) {
    return false;
  }
  ::killpg(pid_, SIGKILL);
  int st = 0;
  while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
  }
  exit_status_ = statusFromWait(st);
  // The reader may not have read the last of the pipe yet: a caller that saw the exit must
  // also see everything written before it. The group is dead, so EOF follows; the bound is
  // for a grandchild that left the group and still holds the pipe.
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, std::chrono::seconds(2), [this] { return eof_; });
  return true;
}

bool ChildProcess::running() { return !reapIfExited(false); }

std::optional<int> ChildProcess::exitStatus() {
  reapIfExited(false);
  return exit_status_;
}

std::optional<int> ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!reapIfExited(false)) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return exit_status_;
}

int ChildProcess::terminate(std::chrono::milliseconds grace) {
  if (reapIfExited(false)) return *exit_status_;
  ::killpg(pid_, SIGTERM);
  if (wait(grace)) return *exit_status_;
  return kill();
}

int ChildProcess::kill() {
  if (reapIfExited(false)) return *exit_status_;
  ::killpg(pid_, SIGKILL);
  reapIfExited(true);
  return *exit_status_;
}

std::optional<std::string> locateReachServer() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path sibling = self.parent_path() / "reach-server";
    if (isExecutable(sibling)) return sibling.string();
  }
  if (const char* env = std::getenv("REACH_SERVER_BIN"); env && isExecutable(env)) {
    return std::string(env);
  }
  return resolveExecutable("reach-server");
}

LocalReachServer startLocalReachServer(const std::string& binary,
                                       const std::vector<std::string>& extra_args,
                                       std::chrono::milliseconds timeout,
                                       ChildProcess::Options options) {
  std::string path = binary;
  if (path.empty()) {
    const auto found = locateReachServer();
    if (!found) {
      throw std::runtime_error(
          "no reach-server next to this executable, in $REACH_SERVER_BIN or in PATH");
    }
    path = *found;
  }
  std::vector<std::string> args;
  bool has_listen = false;
  for (const auto& a : extra_args) has_listen |= a == "--listen" || a.starts_with("--listen=");
  if (!has_listen) args = {"--listen", "127.0.0.1:0"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());

  LocalReachServer server;
  server.process = ChildProcess::start(path, args, std::move(options));
  static constexpr std::string_view kPrefix = "reach-server listening on ";
  const auto line = server.process->waitForLine(kPrefix, timeout);
  if (!line) {
    std::string tail;
    for (const auto& l : server.process->output()) tail += "\n  " + l;
    server.process->terminate(std::chrono::seconds(1));
    throw std::runtime_error(path + " did not report its address within " +
                             std::to_string(timeout.count()) + " ms; its output:" + tail);
  }
  const std::string hostport = line->substr(kPrefix.size());
  const auto colon = hostport.rfind(':');
  if (colon == std::string::npos) throw std::runtime_error("bad address line: " + *line);
  server.port = std::stoi(hostport.substr(colon + 1));
  server.address = "127.0.0.1:" + std::to_string(server.port);
  return server;
}

}  // namespace reach
