# reach-agent: experiment configs, training loop with curriculum and checkpoints, evaluation
# reports and pictures. reach_agent_app has no gRPC (tests drive it with the toy env); the
# reach-server environments and the command line are added on top.
add_library(reach_agent_app STATIC
  src/action_space_adapter.cc
  src/agent_factory.cc
  src/checkpoint.cc
  src/checkpoint_evaluation.cc
  src/curriculum_callback.cc
  src/curriculum_state.cc
  src/evaluation.cc
  src/image_target_env.cc
  src/latent_model.cc
  src/camera_observation_env.cc
  src/target_extractors.cc
  src/experiment_config.cc
  src/pictures.cc
  src/progress.cc
  src/report.cc
  src/run_lock.cc
  src/run_status.cc
  src/trainer.cc
  src/training_metrics.cc
  src/watched_episode.cc)
target_include_directories(reach_agent_app PUBLIC include)
target_link_libraries(reach_agent_app
  PUBLIC reach_rl reach_common reach_vision
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json opencv_core opencv_imgproc)

if(TARGET reach_agent_env)
  add_library(reach_agent_server_envs STATIC src/reach_env_provider.cc)
  target_link_libraries(reach_agent_server_envs PUBLIC reach_agent_app reach_agent_env)
  add_executable(reach-agent src/main.cc)
  target_link_libraries(reach-agent PRIVATE reach_agent_server_envs CLI11::CLI11)
  # The local server is found next to the executable; build it with the agent.
  if(TARGET reach-server)
    add_dependencies(reach-agent reach-server)
  endif()
endif()
