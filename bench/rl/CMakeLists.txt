add_executable(reach-bench-rl update_bench.cc)
target_link_libraries(reach-bench-rl PRIVATE reach_rl benchmark::benchmark)
