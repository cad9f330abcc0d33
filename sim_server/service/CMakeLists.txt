# gRPC layer: request validation and translation onto reach_sim / reach_render, the session
# manager, the batch thread pool, and the reach-server executable.
add_library(reach_service STATIC
  src/camera_renderer.cc
  src/proto_convert.cc
  src/request_validation.cc
  src/server.cc
  src/session_manager.cc
  src/sim_service.cc
  src/thread_pool.cc
  src/token_guard.cc)
target_include_directories(reach_service PUBLIC include PRIVATE src)
target_link_libraries(reach_service
  PUBLIC reach_proto reach_sim reach_render reach_common
  PRIVATE gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog Threads::Threads)

add_executable(reach-server src/server_main.cc)
target_link_libraries(reach-server PRIVATE reach_service CLI11::CLI11 spdlog::spdlog yaml-cpp)
