#include "reach/agent/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace reach::agent {
namespace {

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// What the holder wrote, on one line: "process 1234 (reach-agent), since ...".
std::string holderOf(int fd) {
  char buf[256] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "another process" : s;
}

}  // namespace

RunFolderLock::RunFolderLock(const std::string& dir) : dir_(dir) {
  std::filesystem::create_directories(dir);
  const std::string path = (std::filesystem::path(dir) / ".lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = holderOf(fd_);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      throw std::runtime_error("run folder " + dir + " is in use by " + holder +
                               "; wait for it to finish, stop it, or train into another --out");
    }
    throw std::runtime_error("cannot lock " + path + ": " + std::strerror(err));
  }
  char name[64] = "reach-agent";
  if (const int n = static_cast<int>(::readlink("/proc/self/exe", name, sizeof name - 1)); n > 0) {
    name[n] = 0;
  }
  const std::string who = "process " + std::to_string(::getpid()) + " (" +
                          std::filesystem::path(name).filename().string() + "), since " + utcNow() +
                          "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, who.data(), who.size(), 0) < 0) {
    // The hold stands without the note; only the message of a refused trainer is poorer.
  }
}

RunFolderLock::RunFolderLock(RunFolderLock&& other) noexcept
    : dir_(std::move(other.dir_)), fd_(other.fd_) {
  other.fd_ = -1;
}

RunFolderLock::~RunFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace reach::agent
