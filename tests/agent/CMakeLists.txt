# Tests of the trainer's gRPC side. They start real reach-server children.

# ChildProcess (reach_common) and GrpcVecEnv (reach_agent_env).
add_executable(agent_env_test
  child_process_test.cc
  env_dns_test.cc
  env_security_test.cc
  env_test_support.cc
  env_test.cc
  server_pool_test.cc)
# reach_test_server: the throwaway certificates (TestCerts) for the TLS test. The env's src/,
# reach_proto and gRPC: ServerPool (private to reach_agent_env) is tested on its own.
target_include_directories(agent_env_test PRIVATE ${REACH_SOURCE_ROOT}/rl_client/env/src)
target_link_libraries(agent_env_test PRIVATE reach_agent_env reach_common reach_test_server
  reach_proto gRPC::grpc++ GTest::gtest_main)
target_compile_definitions(agent_env_test PRIVATE REACH_SERVER_BIN="$<TARGET_FILE:reach-server>")
add_dependencies(agent_env_test reach-server)
gtest_discover_tests(agent_env_test PROPERTIES TIMEOUT 300)

# App tests (reach-agent) go below.

# ---- agent_app_test: reach-agent's configs, training loop, checkpoints and reports ----
# (owned by the app; the learning test starts a real reach-server.)
if(TARGET reach_agent_app)
  add_executable(agent_app_test
    app_config_test.cc
    app_failover_test.cc
    app_hardening_test.cc
    app_image_eval_test.cc
    app_latent_test.cc
    app_learning_test.cc
    app_report_reproduction_test.cc
    app_report_test.cc
    app_toy_provider.cc
    app_training_test.cc)
  target_link_libraries(agent_app_test PRIVATE
    reach_agent_app reach_rl reach_common nlohmann_json::nlohmann_json
    GTest::gtest_main)
  target_compile_definitions(agent_app_test PRIVATE
    REACH_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/rl_client/experiments")
  if(TARGET reach_agent_server_envs AND TARGET reach-server)
    target_link_libraries(agent_app_test PRIVATE reach_agent_server_envs)
    target_compile_definitions(agent_app_test PRIVATE REACH_APP_WITH_SERVER=1
      REACH_SERVER_BIN="$<TARGET_FILE:reach-server>")
    add_dependencies(agent_app_test reach-server)
  endif()
  # The command line's own checks (signals, file size limits) run the real binary.
  if(TARGET reach-agent)
    target_compile_definitions(agent_app_test PRIVATE
      REACH_AGENT_BIN="$<TARGET_FILE:reach-agent>")
    add_dependencies(agent_app_test reach-agent)
  endif()
  gtest_discover_tests(agent_app_test PROPERTIES TIMEOUT 300)
endif()
