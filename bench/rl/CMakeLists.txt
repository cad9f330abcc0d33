add_executable(reach-bench-rl refine_bench.cc update_bench.cc)
target_link_libraries(reach-bench-rl PRIVATE reach_rl benchmark::benchmark)
