// White-box tests of the session manager and the batch pool (no server process).
#include "session_manager.h"

#include <gtest/gtest.h>

#include <atomic>
#include <regex>
#include <set>
#include <thread>

#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "thread_pool.h"

namespace reach::service {
namespace {

std::unique_ptr<sim::SimWorld> newWorld(std::uint64_t seed) {
  static const auto scene = sim::loadSceneConfig(sim::defaultSceneFile());
  static const auto model = sim::loadRobotModel(scene->robot_urdf, scene->tool_frame);
  return std::make_unique<sim::SimWorld>(model, scene, sim::SessionOptions{}, seed);
}

TEST(SessionManagerTest, LimitAndUnguessableDistinctIds) {
  SessionManager m(3, std::chrono::milliseconds(0));
  std::set<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    auto s = m.add(newWorld(1));  // the same seed must not give the same id
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(std::regex_match(s->id, std::regex("[0-9a-f]{32}"))) << s->id;
    ids.insert(s->id);
  }
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_EQ(m.add(newWorld(1)), nullptr);
  EXPECT_TRUE(m.close(*ids.begin()));
  EXPECT_FALSE(m.close(*ids.begin()));
  EXPECT_NE(m.add(newWorld(1)), nullptr);
  EXPECT_EQ(m.size(), 3u);
}

TEST(SessionManagerTest, IdleSessionsExpireButBusyOnesStay) {
  SessionManager m(8, std::chrono::hours(1));  // the reaper thread will not fire in this test
  auto idle = m.add(newWorld(1));
  auto busy = m.add(newWorld(2));
  auto fresh = m.add(newWorld(3));
  const auto later = Clock::now() + std::chrono::minutes(90);
  fresh->last_used.store(later.time_since_epoch().count());
  {
    std::lock_guard in_use(busy->mu);  // a call in flight
    m.reapExpired(later);
  }
  EXPECT_EQ(m.find(idle->id).lookup, SessionManager::Lookup::kExpired);
  EXPECT_EQ(m.find(busy->id).lookup, SessionManager::Lookup::kFound);
  EXPECT_EQ(m.find(fresh->id).lookup, SessionManager::Lookup::kFound);
  EXPECT_EQ(m.find("feedfeedfeedfeedfeedfeedfeedfeed").lookup, SessionManager::Lookup::kUnknown);
  EXPECT_EQ(m.size(), 2u);
}

TEST(SessionManagerTest, ReaperThreadExpiresIdleSessions) {
  SessionManager m(8, std::chrono::milliseconds(100));
  auto s = m.add(newWorld(1));
  const std::string id = s->id;
  s.reset();
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (m.size() > 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(m.find(id).lookup, SessionManager::Lookup::kExpired);
}

TEST(ThreadPoolTest, EveryIndexRunsOnceAndConcurrencyIsBounded) {
  ThreadPool pool(2);
  EXPECT_EQ(pool.size(), 2);
  std::atomic<int> inside{0}, most{0};
  std::vector<std::thread> callers;
  std::vector<std::vector<int>> hits(4, std::vector<int>(50, 0));
  for (int c = 0; c < 4; ++c) {
    callers.emplace_back([&, c] {
      pool.parallelFor(50, [&](std::size_t i) {
        const int now = ++inside;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        ++hits[c][i];
        --inside;
      });
    });
  }
  for (auto& t : callers) t.join();
  for (const auto& h : hits) {
    for (int n : h) EXPECT_EQ(n, 1);
  }
  EXPECT_LE(most.load(), 2);
  EXPECT_GE(most.load(), 1);
  pool.parallelFor(0, [](std::size_t) { FAIL() << "no items, no calls"; });
}

}  // namespace
}  // namespace reach::service
