#include "thread_pool.h"

#include <algorithm>

namespace reach::service {

ThreadPool::ThreadPool(int threads) {
  const int n = std::max(1, threads);
  workers_.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn) {
  if (n == 0) return;
  Job job;
  job.fn = &fn;
  job.count = n;
  std::unique_lock lock(mu_);
  if (tail_) {
    tail_->queue_next = &job;
  } else {
    head_ = &job;
  }
  tail_ = &job;
  lock.unlock();
  if (n == 1) {
    work_ready_.notify_one();
  } else {
    work_ready_.notify_all();
  }
  lock.lock();
  job.done.wait(lock, [&] { return job.finished == job.count; });
}

void ThreadPool::removeFromQueue(Job* job) {
  // Jobs are only removed from the head: a job leaves the queue once all its indices are
  // handed out, and it is always the first with indices left.
  head_ = job->queue_next;
  if (!head_) tail_ = nullptr;
  job->queue_next = nullptr;
}

void ThreadPool::workerLoop() {
  std::unique_lock lock(mu_);
  for (;;) {
    work_ready_.wait(lock, [&] { return stopping_ || head_ != nullptr; });
    if (!head_) return;  // stopping with nothing left
    Job* job = head_;
    const std::size_t index = job->next++;
    if (job->next == job->count) removeFromQueue(job);
    lock.unlock();
    (*job->fn)(index);
    lock.lock();
    if (++job->finished == job->count) job->done.notify_one();
  }
}

}  // namespace reach::service
