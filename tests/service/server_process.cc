#include "server_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

namespace reach::testing {
namespace {

constexpr const char* kPrefix = "reach-server listening on ";

// Only async-signal-safe calls between fork and exec: the test process has threads.
[[noreturn]] void execChild(const char* binary, char* const* argv, int out_fd,
                            char* const* envp = environ) {
  dup2(out_fd, STDOUT_FILENO);
  execve(binary, argv, envp);
  _exit(127);
}

int decodeStatus(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

std::string defaultServerBinary() { return REACH_SERVER_BIN; }

ServerProcess::ServerProcess(std::vector<std::string> args, std::string binary,
                             std::vector<std::string> env) {
  args.insert(args.begin(), {"--listen", "127.0.0.1:0"});
  std::vector<char*> argv;
  argv.push_back(binary.data());
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) envp.push_back(*e);
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    close(fds[0]);
    execChild(binary.c_str(), argv.data(), fds[1], envp.data());
  }
  close(fds[1]);
  try {
    readListeningLine(fds[0]);
  } catch (...) {
    close(fds[0]);
    stop(SIGKILL);
    throw;
  }
  drain_ = std::thread([fd = fds[0]] {
    char buf[256];
    while (read(fd, buf, sizeof buf) > 0) {
    }
    close(fd);
  });
}

void ServerProcess::readListeningLine(int fd) {
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (line.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd, POLLIN, 0};
    if (left.count() <= 0 || poll(&p, 1, static_cast<int>(left.count())) <= 0) {
      throw std::runtime_error("reach-server printed no listening line within 60 s");
    }
    char buf[256];
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) throw std::runtime_error("reach-server exited before listening: " + line);
    line.append(buf, static_cast<std::size_t>(n));
  }
  line.resize(line.find('\n'));
  const auto at = line.find(kPrefix);
  if (at == std::string::npos) throw std::runtime_error("unexpected server output: " + line);
  address_ = line.substr(at + std::strlen(kPrefix));
  port_ = std::stoi(address_.substr(address_.rfind(':') + 1));
}

bool ServerProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exit_status_ = decodeStatus(status);
    pid_ = -1;
    return false;
  }
  return true;
}

int ServerProcess::stop(int sig, double timeout_s) {
  if (!running()) return exit_status_;
  kill(pid_, sig);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) return exit_status_;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

int ServerProcess::runToExit(std::vector<std::string> args, std::string binary, double timeout_s) {
  std::vector<char*> argv;
  argv.push_back(binary.data());
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int devnull = open("/dev/null", O_WRONLY | O_CLOEXEC);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) execChild(binary.c_str(), argv.data(), devnull);
  close(devnull);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return decodeStatus(status);
}

ServerProcess::~ServerProcess() {
  if (running()) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (drain_.joinable()) drain_.join();
}

}  // namespace reach::testing
