# Command line clients of reach-server.
add_executable(reach-demo reach_demo.cc)
target_link_libraries(reach-demo PRIVATE reach_proto reach_common reach_rpc_client gRPC::grpc++ CLI11::CLI11)

# grpc.health.v1 Check for container health checks and exec probes (TLS included).
add_executable(reach-health-probe reach_health_probe.cc)
target_link_libraries(reach-health-probe PRIVATE reach_std_proto reach_common reach_rpc_client gRPC::grpc++
  CLI11::CLI11)
