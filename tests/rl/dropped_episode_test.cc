// Episodes an environment reports as lost in flight (a server went away) must never reach
// the replay buffer nor the episode callbacks.
#include <gtest/gtest.h>

#include "reach/rl/env.h"
#include "reach/rl/td3.h"
#include "reach/rl/toy_env.h"

namespace reach::rl {
namespace {

// Marks env 0's step as dropped every third vector step.
class DroppingEnv final : public VecEnvWrapper {
 public:
  using VecEnvWrapper::VecEnvWrapper;
  void step(const ConstMatRef<Real>& actions, StepBatch& out) override {
    VecEnvWrapper::step(actions, out);
    if (++steps_ % 3 == 0) {
      out.dropped[0] = 1;
      ++dropped_;
    }
  }
  int dropped() const { return dropped_; }

 private:
  int steps_ = 0, dropped_ = 0;
};

class CountingCallback final : public TrainingCallback {
 public:
  void onEpisodeEnd(OffPolicyAgent&, const EpisodeSummary&) override { ++episodes; }
  int episodes = 0;
};

TEST(DroppedEpisodes, AreNeitherStoredNorReported) {
  std::vector<std::unique_ptr<GoalEnv>> envs;
  for (int i = 0; i < 2; ++i) envs.push_back(std::make_unique<ToyArmEnv>(ToyArmConfig{}, 10 + i));
  DroppingEnv env(std::make_unique<SerialVecEnv>(std::move(envs)));
  OffPolicyConfig c;
  c.obs_dim = 6;
  c.goal_dim = 2;
  c.action_dim = 2;
  c.hidden = {16, 16};
  c.batch_size = 8;
  c.buffer_size = 1000;
  c.learning_starts = 1000;  // collection only
  c.her.goal_offset_in_obs = 2;
  c.her.k = 0;
  Td3 agent(c);
  CountingCallback cb;
  agent.learn(env, 60, &cb);  // 30 vector steps of 2 one-step episodes
  EXPECT_EQ(env.dropped(), 10);
  EXPECT_EQ(cb.episodes, 60 - 10);
  EXPECT_EQ(agent.replay().size(), 60 - 10);
}

}  // namespace
}  // namespace reach::rl
