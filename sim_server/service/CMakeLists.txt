# gRPC layer: request validation and translation onto reach_sim / reach_render, the session
# manager, the batch thread pool, the token guard (reach_service); the server around it, with
# the standard health and reflection services (reach_server); the reach-server
# executable. The server is a library of its own because gRPC's reflection library carries its
# own copy of the reflection protos: a binary that also has them (the tests' clients do) must
# not link it, or protobuf aborts at start-up on the duplicate descriptors.
add_library(reach_service STATIC
  src/appearance_convert.cc
  src/camera_renderer.cc
  src/proto_convert.cc
  src/request_validation.cc
  src/session_manager.cc
  src/sim_service.cc
  src/thread_pool.cc
  src/token_guard.cc)
target_include_directories(reach_service PUBLIC include PRIVATE src)
target_link_libraries(reach_service
  PUBLIC reach_proto reach_sim reach_render reach_common
  PRIVATE gRPC::grpc++ spdlog::spdlog Threads::Threads)

add_library(reach_server STATIC src/server.cc)
target_include_directories(reach_server PUBLIC include PRIVATE src)
target_link_libraries(reach_server
  PUBLIC reach_service
  PRIVATE gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog Threads::Threads)

add_executable(reach-server src/server_main.cc)
target_link_libraries(reach-server PRIVATE reach_server CLI11::CLI11 spdlog::spdlog yaml-cpp)
