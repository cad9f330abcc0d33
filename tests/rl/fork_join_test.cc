// ForkJoin: both lanes run on every call, on two threads, and an exception from either lane
// reaches the caller without losing the worker.
#include "reach/rl/fork_join.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

namespace reach::rl {
namespace {

TEST(ForkJoin, RunsBothLanesOnTwoThreadsEveryTime) {
  ForkJoin fork;
  std::thread::id ids[2];
  long sums[2] = {0, 0};
  for (int call = 1; call <= 20000; ++call) {
    auto task = [&](int lane) {
      ids[lane] = std::this_thread::get_id();
      sums[lane] += call;
    };
    fork.run(task);
  }
  const long want = 20000L * 20001L / 2;
  EXPECT_EQ(sums[0], want);
  EXPECT_EQ(sums[1], want);
  EXPECT_EQ(ids[0], std::this_thread::get_id());
  EXPECT_NE(ids[1], ids[0]);
}

TEST(ForkJoin, RethrowsEitherLanesErrorAndKeepsWorking) {
  ForkJoin fork;
  for (int thrower : {0, 1}) {
    int done = 0;
    auto failing = [&](int lane) {
      if (lane == thrower) throw std::runtime_error("lane " + std::to_string(lane));
      ++done;  // the other lane finishes before run() returns
    };
    try {
      fork.run(failing);
      ADD_FAILURE() << "no exception from lane " << thrower;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "lane " + std::to_string(thrower));
    }
    EXPECT_EQ(done, 1);
  }
  bool ran[2] = {false, false};  // one flag per lane: the lanes run at the same time
  auto fine = [&](int lane) { ran[lane] = true; };
  fork.run(fine);
  EXPECT_TRUE(ran[0]);
  EXPECT_TRUE(ran[1]);
}

}  // namespace
}  // namespace reach::rl
