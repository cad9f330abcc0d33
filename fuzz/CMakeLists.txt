# Fuzz targets (fuzz_target.h). -DREACH_FUZZ=ON (clang): each links libFuzzer, for
# scripts/fuzz.sh. Otherwise each links the replay driver and ctest replays its corpus.

function(reach_fuzz_target name)
  add_executable(${name}_fuzz ${name}_fuzz.cc $<$<NOT:$<BOOL:${REACH_FUZZ}>>:replay_main.cc>)
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${ARGN})
  if(REACH_FUZZ)
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  elseif(REACH_BUILD_TESTS)
    add_test(NAME fuzz_replay.${name}
             COMMAND ${name}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
endfunction()

reach_fuzz_target(experiment_config reach_agent_app)
reach_fuzz_target(checkpoint_manifest reach_agent_app nlohmann_json::nlohmann_json)
reach_fuzz_target(agent_file reach_rl)
reach_fuzz_target(urdf reach_sim)
reach_fuzz_target(scene_config reach_sim)
reach_fuzz_target(service_request reach_service)
reach_fuzz_target(web_routes reach_web reach_agent_app PkgConfig::HTTPLIB)
