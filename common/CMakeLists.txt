configure_file(include/reach/common/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/reach/common/version.h @ONLY)
add_library(reach_common STATIC src/action_space.cc src/atomic_file.cc src/camera.cc
            src/child_process.cc src/file_checks.cc src/png.cc src/rpc_security.cc
            src/utf8.cc)
target_include_directories(reach_common PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(reach_common PUBLIC Eigen3::Eigen Threads::Threads PRIVATE PNG::PNG)

# Client channels to reach-server (TLS, token, shared limits); kept apart so that reach_common
# stays free of gRPC.
add_library(reach_rpc_client STATIC src/rpc_channel.cc)
target_link_libraries(reach_rpc_client PUBLIC reach_common PRIVATE gRPC::grpc++)
