#pragma once
// A fixed set of worker threads that runs the items of a batch in parallel. The caller
// blocks until every item of its batch is done; several batches may be in flight at once
// and share the workers, so the pool size bounds the server's batch parallelism.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace reach::service {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // Calls fn(i) for i in [0, n) on the workers and returns when all calls returned.
  // fn must not throw. No heap allocation per call.
  void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn);
  int size() const { return static_cast<int>(workers_.size()); }

 private:
  // Lives on the caller's stack for the duration of parallelFor.
  struct Job {
    const std::function<void(std::size_t)>* fn = nullptr;
    std::size_t count = 0;
    std::size_t next = 0;      // next index to hand out (guarded by mu_)
    std::size_t finished = 0;  // guarded by mu_
    Job* queue_next = nullptr;
    std::condition_variable done;
  };

  void workerLoop();
  void removeFromQueue(Job* job);

  std::mutex mu_;
  std::condition_variable work_ready_;
  Job* head_ = nullptr;  // FIFO of jobs with indices left to hand out
  Job* tail_ = nullptr;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace reach::service
