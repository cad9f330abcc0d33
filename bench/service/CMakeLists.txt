# The benchmark starts its own reach-server through the integration tests' process fixture.
if(NOT TARGET reach_test_server)
  add_library(reach_test_server STATIC ${REACH_SOURCE_ROOT}/tests/service/server_process.cc)
  target_include_directories(reach_test_server PUBLIC ${REACH_SOURCE_ROOT}/tests/service)
  target_compile_definitions(reach_test_server PRIVATE REACH_SERVER_BIN="$<TARGET_FILE:reach-server>")
  add_dependencies(reach_test_server reach-server)
endif()
add_executable(reach-bench-service service_bench.cc alloc_counter.cc)
target_link_libraries(reach-bench-service PRIVATE
  reach_service reach_test_server reach_proto reach_common gRPC::grpc++ benchmark::benchmark)
# reach-soak (scripts/soak.sh): many clients for minutes, per-minute latency and server memory.
add_executable(reach-soak soak.cc)
target_link_libraries(reach-soak PRIVATE reach_test_server reach_proto reach_common gRPC::grpc++)
