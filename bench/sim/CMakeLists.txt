add_executable(reach-bench-sim sim_bench.cc)
target_link_libraries(reach-bench-sim PRIVATE reach_sim benchmark::benchmark)
