add_executable(reach-bench-sim sim_bench.cc)
target_link_libraries(reach-bench-sim PRIVATE reach_sim benchmark::benchmark)
add_executable(reach-a1-ceiling a1_ceiling.cc)
target_link_libraries(reach-a1-ceiling PRIVATE reach_sim reach_common)
