#include "reach/rl/fork_join.h"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define REACH_CPU_RELAX() _mm_pause()
#else
#define REACH_CPU_RELAX() std::this_thread::yield()
#endif

namespace reach::rl {

namespace {

// Longer than the gaps between the critic passes of one update (~1-100 us), far shorter than
// the learner's waits for the simulator, when the core is better left to the server.
constexpr auto kSpin = std::chrono::microseconds(50);

// Returns once value != seen: spins, then sleeps on the atomic.
std::uint32_t awaitChange(const std::atomic<std::uint32_t>& value, std::uint32_t seen) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 1;; ++i) {
    const std::uint32_t now = value.load(std::memory_order_acquire);
    if (now != seen) return now;
    REACH_CPU_RELAX();
    if (i % 16 == 0 && std::chrono::steady_clock::now() > until) break;
  }
  for (;;) {
    value.wait(seen, std::memory_order_acquire);
    const std::uint32_t now = value.load(std::memory_order_acquire);
    if (now != seen) return now;
  }
}

}  // namespace

ForkJoin::ForkJoin() : worker_([this] { work(); }) {}

ForkJoin::~ForkJoin() {
  quit_.store(true, std::memory_order_relaxed);
  started_.fetch_add(1, std::memory_order_release);
  started_.notify_one();
  worker_.join();
}

void ForkJoin::dispatch() {
  started_.fetch_add(1, std::memory_order_release);
  started_.notify_one();
}

void ForkJoin::join() {
  const std::uint32_t target = started_.load(std::memory_order_relaxed);
  std::uint32_t done = finished_.load(std::memory_order_acquire);
  while (done != target) done = awaitChange(finished_, done);
}

void ForkJoin::work() {
  std::uint32_t seen = 0;
  for (;;) {
    seen = awaitChange(started_, seen);
    if (quit_.load(std::memory_order_relaxed)) return;
    try {
      call_(context_, 1);
    } catch (...) {
      error_ = std::current_exception();
    }
    finished_.store(seen, std::memory_order_release);
    finished_.notify_one();
  }
}

}  // namespace reach::rl
