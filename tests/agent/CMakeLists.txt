# Tests of the trainer's gRPC side. They start real reach-server children.

# ChildProcess (reach_common) and GrpcVecEnv (reach_agent_env).
add_executable(agent_env_test
  child_process_test.cc
  env_test.cc)
target_link_libraries(agent_env_test PRIVATE reach_agent_env reach_common GTest::gtest_main)
target_compile_definitions(agent_env_test PRIVATE REACH_SERVER_BIN="$<TARGET_FILE:reach-server>")
add_dependencies(agent_env_test reach-server)
gtest_discover_tests(agent_env_test PROPERTIES TIMEOUT 300)

# App tests (reach-agent) go below.
