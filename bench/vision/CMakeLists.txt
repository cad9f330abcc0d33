add_executable(reach-bench-vision vision_bench.cc)
target_link_libraries(reach-bench-vision PRIVATE reach_vision reach_vision_record reach_common
  benchmark::benchmark)
add_dependencies(reach-bench-vision reach-server)
