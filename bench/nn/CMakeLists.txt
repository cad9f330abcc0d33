add_executable(reach-bench-nn conv_bench.cc)
target_link_libraries(reach-bench-nn PRIVATE reach_nn benchmark::benchmark)
