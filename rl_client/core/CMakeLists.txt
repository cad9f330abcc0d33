# reach_rl: replay/HER, TD3/DDPG/SAC, curricula, on reach_nn's networks. No gRPC: environments
# come in through the VecGoalEnv interface.
add_library(reach_rl STATIC
  src/async_step.cc
  src/critic_ensemble.cc
  src/curriculum.cc
  src/env.cc
  src/fork_join.cc
  src/her.cc
  src/local_refiner.cc
  src/normalizer.cc
  src/off_policy.cc
  src/replay_buffer.cc
  src/reward.cc
  src/sac.cc
  src/td3.cc
  src/toy_env.cc)
target_include_directories(reach_rl PUBLIC include)
target_link_libraries(reach_rl PUBLIC reach_nn reach_common Eigen3::Eigen Threads::Threads)
