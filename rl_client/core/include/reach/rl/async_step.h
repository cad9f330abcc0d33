#pragma once
// Runs VecGoalEnv::step on a worker thread so that the learner can train while the
// simulator works on the step (the server on one core, the learner on the other). The
// worker lives as long as this object; one step is in flight at a time.
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "reach/rl/env.h"

namespace reach::rl {

class AsyncStepper {
 public:
  explicit AsyncStepper(VecGoalEnv& env);
  ~AsyncStepper();
  AsyncStepper(const AsyncStepper&) = delete;
  AsyncStepper& operator=(const AsyncStepper&) = delete;

  // Starts env.step(actions, out); both must stay untouched until wait() returns.
  void start(const MatR& actions, StepBatch& out);
  // Blocks until the step is done; rethrows what the step threw.
  void wait();
  // Whether the step started last is still running (the simulator busy).
  bool inFlight();

 private:
  void run();

  VecGoalEnv& env_;
  std::mutex mutex_;
  std::condition_variable cv_;
  const MatR* actions_ = nullptr;
  StepBatch* out_ = nullptr;
  bool pending_ = false, busy_ = false, quit_ = false;
  std::exception_ptr error_;
  std::thread worker_;
};

}  // namespace reach::rl
