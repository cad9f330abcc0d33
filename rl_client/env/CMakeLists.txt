# reach_agent_env: the Reach task over gRPC (reach-server sessions) as a reach_rl VecGoalEnv.
add_library(reach_agent_env STATIC
  src/grpc_vec_env.cc
  src/server_names.cc
  src/server_pool.cc
  src/server_pool_resolution.cc)
target_include_directories(reach_agent_env PUBLIC include PRIVATE src)
target_link_libraries(reach_agent_env
  PUBLIC reach_rl reach_common reach_vision
  PRIVATE reach_proto reach_rpc_client reach_vision_rpc gRPC::grpc++)
