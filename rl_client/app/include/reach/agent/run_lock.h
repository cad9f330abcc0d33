#pragma once
// An exclusive hold on a run folder while a trainer writes it: flock(2) on RUN/.lock. The
// kernel drops the hold when the process ends, however it ends (kill -9 included), so a crash
// never leaves a stale lock behind; the file keeps the holder's pid and start time for the
// message that a second trainer on the folder gets at once.
#include <string>

namespace reach::agent {

class RunFolderLock {
 public:
  // Creates dir if needed. Throws std::runtime_error naming the process that holds it.
  explicit RunFolderLock(const std::string& dir);
  ~RunFolderLock();
  RunFolderLock(RunFolderLock&& other) noexcept;
  RunFolderLock& operator=(RunFolderLock&&) = delete;
  RunFolderLock(const RunFolderLock&) = delete;
  RunFolderLock& operator=(const RunFolderLock&) = delete;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  int fd_ = -1;
};

}  // namespace reach::agent
