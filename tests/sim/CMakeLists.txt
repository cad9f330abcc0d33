add_executable(sim_test
  appearance_test.cc
  contacts_test.cc
  determinism_test.cc
  execute_test.cc
  kinematics_test.cc
  reachability_test.cc
  robot_model_test.cc
  scene_config_test.cc
  servo_test.cc
  spawn_test.cc
  trajectory_test.cc)
target_link_libraries(sim_test PRIVATE reach_sim GTest::gtest_main)
target_compile_definitions(sim_test PRIVATE
  REACH_SIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  REACH_DOCS_DIR="${REACH_SOURCE_ROOT}/docs")
gtest_discover_tests(sim_test)
