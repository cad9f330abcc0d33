# Camera replies as vision frames, for the gRPC clients (reach_vision itself has no gRPC).
add_library(reach_vision_rpc STATIC src/rpc_frames.cc)
target_include_directories(reach_vision_rpc PUBLIC include)
target_link_libraries(reach_vision_rpc PUBLIC reach_vision reach_proto PRIVATE reach_common)
