# reach_rl: networks, replay/HER, TD3/DDPG/SAC, curricula. No gRPC: environments come in
# through the VecGoalEnv interface.
add_library(reach_rl STATIC
  src/async_step.cc
  src/binary_io.cc
  src/critic_ensemble.cc
  src/curriculum.cc
  src/env.cc
  src/gemm_avx2.cc
  src/her.cc
  src/local_refiner.cc
  src/mlp.cc
  src/normalizer.cc
  src/off_policy.cc
  src/replay_buffer.cc
  src/reward.cc
  src/sac.cc
  src/simd_dispatch.cc
  src/td3.cc
  src/toy_env.cc)
target_include_directories(reach_rl PUBLIC include)
target_link_libraries(reach_rl PUBLIC reach_common Eigen3::Eigen Threads::Threads)
# One thread everywhere: the trainer runs one process per core.
target_compile_definitions(reach_rl PUBLIC EIGEN_DONT_PARALLELIZE)
