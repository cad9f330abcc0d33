# reach-vision: records data sets from reach-server (gRPC) and runs the vision layer on them.
# The recorder is a library of its own so that integration tests can drive it.
add_library(reach_vision_record STATIC src/frame_recorder.cc)
target_include_directories(reach_vision_record PUBLIC src)
target_link_libraries(reach_vision_record
  PUBLIC reach_vision reach_common
  PRIVATE reach_vision_rpc reach_rpc_client reach_proto gRPC::grpc++)

add_executable(reach-vision src/main.cc src/appearance_grid.cc)
target_link_libraries(reach-vision PRIVATE reach_vision_record reach_vision CLI11::CLI11)
# The local server is found next to the executable; build it with the tool.
if(TARGET reach-server)
  add_dependencies(reach-vision reach-server)
endif()
