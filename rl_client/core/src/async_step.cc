#include "reach/rl/async_step.h"

#include <utility>

namespace reach::rl {

AsyncStepper::AsyncStepper(VecGoalEnv& env) : env_(env), worker_([this] { run(); }) {}

AsyncStepper::~AsyncStepper() {
  {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return !pending_ && !busy_; });
    quit_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void AsyncStepper::start(const MatR& actions, StepBatch& out) {
  {
    std::lock_guard lock(mutex_);
    actions_ = &actions;
    out_ = &out;
    pending_ = true;
  }
  cv_.notify_all();
}

void AsyncStepper::wait() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !pending_ && !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

bool AsyncStepper::inFlight() {
  std::lock_guard lock(mutex_);
  return pending_ || busy_;
}

void AsyncStepper::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return pending_ || quit_; });
    if (quit_) return;
    pending_ = false;
    busy_ = true;
    lock.unlock();
    try {
      env_.step(*actions_, *out_);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      lock.unlock();
    }
    lock.lock();
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace reach::rl
