add_executable(reach-bench-render render_bench.cc sensor_bench.cc)
target_link_libraries(reach-bench-render PRIVATE reach_render benchmark::benchmark)
