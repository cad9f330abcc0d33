# Command line clients of reach-server.
add_executable(reach-demo reach_demo.cc)
target_link_libraries(reach-demo PRIVATE reach_proto reach_common reach_rpc_client gRPC::grpc++ CLI11::CLI11)
