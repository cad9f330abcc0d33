# Starts a real reach-server child process; reused by every integration test above the service.
add_library(reach_test_server STATIC dead_port.cc server_process.cc test_certs.cc)
target_include_directories(reach_test_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(reach_test_server PUBLIC reach_common)
target_compile_definitions(reach_test_server PRIVATE REACH_SERVER_BIN="$<TARGET_FILE:reach-server>")
add_dependencies(reach_test_server reach-server)

add_executable(service_test
  appearance_rpc_test.cc
  bad_input_test.cc
  batch_concurrency_test.cc
  batch_reset_after_test.cc
  camera_test.cc
  health_probe_test.cc
  health_reflection_test.cc
  security_test.cc
  server_lifecycle_test.cc
  session_manager_test.cc
  spec_session_test.cc
  target_views_test.cc
  test_client.cc
  trajectory_rpc_test.cc)
# session_manager_test is white-box: it reaches the service's private headers.
target_include_directories(service_test PRIVATE ${REACH_SOURCE_ROOT}/sim_server/service/src)
target_link_libraries(service_test PRIVATE
  reach_test_server reach_service reach_rpc_client reach_proto reach_std_proto reach_common reach_render gRPC::grpc++
  GTest::gtest_main Threads::Threads)
# health_probe_test runs the probe as a child process.
target_compile_definitions(service_test PRIVATE
  REACH_HEALTH_PROBE_BIN="$<TARGET_FILE:reach-health-probe>")
add_dependencies(service_test reach-health-probe)
# The suites start their own servers; generous timeout for the 2-core machine.
gtest_discover_tests(service_test PROPERTIES TIMEOUT 300)
