add_executable(rl_test
  local_refiner_test.cc
  replay_her_test.cc
  reward_normalizer_test.cc
  squashed_gaussian_test.cc
  algorithm_test.cc
  curriculum_test.cc
  critic_ensemble_test.cc
  dropped_episode_test.cc
  fork_join_test.cc
  loaded_values_test.cc
  pixel_actor_test.cc
  training_options_test.cc)
target_link_libraries(rl_test PRIVATE reach_rl GTest::gtest_main)
# The finite-difference helpers of the layer tests.
target_include_directories(rl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../nn)
gtest_discover_tests(rl_test PROPERTIES LABELS rl DISCOVERY_TIMEOUT 30)
# Again on the portable kernels: by default the float networks take the AVX2 path where the
# CPU has it, so the Eigen fallback would otherwise go untested on such machines.
gtest_discover_tests(rl_test TEST_PREFIX "generic."
                     PROPERTIES ENVIRONMENT "REACH_SIMD=generic" LABELS rl DISCOVERY_TIMEOUT 30)
