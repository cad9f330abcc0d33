#pragma once
// Runs one task on two lanes: lane 0 on the calling thread, lane 1 on a worker thread that
// this object keeps for its lifetime. For the twin critics, whose passes touch disjoint
// networks and optimisers, and for refinements of different actions: each lane computes
// exactly what it would alone, so a run is bit-identical with or without the worker. The hand-off
// costs a few microseconds (the worker spins briefly before it sleeps), against ~100 us per critic
// pass.
#include <atomic>
#include <cstdint>
#include <exception>
#include <thread>
#include <utility>

namespace reach::rl {

class ForkJoin {
 public:
  ForkJoin();
  ~ForkJoin();
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  // Calls task(0) here and task(1) on the worker; returns when both are done, rethrowing
  // what either threw (lane 0's first).
  template <typename Task>
  void run(const Task& task) {
    call_ = [](const void* t, int lane) { (*static_cast<const Task*>(t))(lane); };
    context_ = &task;
    dispatch();
    std::exception_ptr mine;
    try {
      task(0);
    } catch (...) {
      mine = std::current_exception();
    }
    join();
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  void dispatch();
  void join();
  void work();

  void (*call_)(const void*, int) = nullptr;
  const void* context_ = nullptr;
  std::exception_ptr error_;
  std::atomic<std::uint32_t> started_{0}, finished_{0};
  std::atomic<bool> quit_{false};
  std::thread worker_;
};

}  // namespace reach::rl
