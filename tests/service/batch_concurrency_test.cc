// BatchStep gives exactly what the same single calls give, and many clients at once run
// without errors.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "reach/common/action_space.h"
#include "reach/common/rng.h"
#include "shared_server.h"

namespace reach::testing {
namespace {

class BatchTest : public SharedServerTest {};

std::vector<double> randomA3(Rng& rng) {
  const auto space = findActionSpace("A3");
  std::vector<double> a(static_cast<std::size_t>(space->activeDims()));
  for (auto& v : a) v = rng.uniform(-1.0, 1.0);
  std::vector<double> targets(kArmJoints);
  space->toJointTargets(a, targets);
  return targets;
}

TEST_F(BatchTest, BatchEqualsSingleCallsInRequestOrder) {
  const std::vector<std::uint64_t> seeds{10, 20, 30};
  std::vector<std::string> batched, single;
  for (auto s : seeds) {
    batched.push_back(client().create(s));
    single.push_back(client().create(s));
  }
  Rng rng(5);
  for (int episode = 0; episode < 4; ++episode) {
    v1::BatchStepRequest req;
    std::vector<std::vector<double>> actions;
    // Reversed order: results must follow the request, not the creation order.
    for (int i = static_cast<int>(seeds.size()) - 1; i >= 0; --i) {
      actions.push_back(randomA3(rng));
      auto* item = req.add_items();
      item->set_session_id(batched[i]);
      item->set_reset(true);
      item->set_execute(true);
      for (double t : actions.back()) item->mutable_execute_request()->add_joint_targets(t);
    }
    v1::BatchStepResponse resp;
    ASSERT_TRUE(client().stub().BatchStep(Client::context().get(), req, &resp).ok());
    ASSERT_EQ(resp.results_size(), static_cast<int>(seeds.size()));
    for (int k = 0; k < resp.results_size(); ++k) {
      const int i = static_cast<int>(seeds.size()) - 1 - k;
      const auto& r = resp.results(k);
      EXPECT_EQ(r.session_id(), batched[i]);
      const v1::Observation reset = client().reset(single[i]);
      const v1::StepResult step = client().execute(single[i], actions[k]);
      EXPECT_EQ(r.reset_observation().SerializeAsString(), reset.SerializeAsString());
      EXPECT_EQ(r.step().SerializeAsString(), step.SerializeAsString());
    }
  }
  // An execute-only item continues the episode that the previous batch started.
  v1::BatchStepRequest more;
  auto* item = more.add_items();
  item->set_session_id(batched[0]);
  item->set_execute(true);
  for (double t : kZero) item->mutable_execute_request()->add_joint_targets(t);
  v1::BatchStepResponse resp;
  ASSERT_TRUE(client().stub().BatchStep(Client::context().get(), more, &resp).ok());
  EXPECT_FALSE(resp.results(0).has_reset_observation());
  EXPECT_EQ(resp.results(0).step().observation().episode_step(), 2u);
  for (const auto& id : batched) client().close(id);
  for (const auto& id : single) client().close(id);
}

TEST_F(BatchTest, EightConcurrentClientsRunTwoHundredEpisodesEach) {
  constexpr int kClients = 8;
  constexpr int kEpisodes = 200;
  std::atomic<int> errors{0};
  std::atomic<int> episodes{0};
  std::vector<std::string> first_error(kClients);
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      try {
        Client own(server().address());
        const std::string id = own.create(static_cast<std::uint64_t>(100 + c));
        Rng rng(static_cast<std::uint64_t>(c));
        for (int e = 0; e < kEpisodes; ++e) {
          own.reset(id);
          const v1::StepResult r = own.execute(id, randomA3(rng));
          if (!std::isfinite(r.distance()) || r.observation().episode_step() != 1u) {
            throw std::runtime_error("bad step result");
          }
          ++episodes;
        }
        own.close(id);
      } catch (const std::exception& e) {
        ++errors;
        first_error[c] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int c = 0; c < kClients; ++c)
    EXPECT_TRUE(first_error[c].empty()) << c << ": " << first_error[c];
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(episodes.load(), kClients * kEpisodes);
}

TEST_F(BatchTest, ConcurrentCallsOnOneSessionSerialise) {
  const std::string id = client().create(77);
  client().reset(id);
  constexpr int kThreads = 4, kCalls = 20;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      Client own(server().address());
      for (int k = 0; k < kCalls; ++k) {
        try {
          own.execute(id, {0.01, 0, 0, 0, 0, 0}, v1::TARGET_KIND_DELTA);
        } catch (const std::exception&) {
          ++failures;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  // Each delta applied exactly once, one after another.
  EXPECT_EQ(client().observe(id).episode_step(), static_cast<unsigned>(kThreads * kCalls));
  client().close(id);
}

}  // namespace
}  // namespace reach::testing
