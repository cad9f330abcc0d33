add_executable(nn_test
  conv2d_test.cc
  gradient_test.cc
  keypoint_learning_test.cc
  kernel_test.cc
  file_values_test.cc
  optimizer_io_test.cc
  spatial_softargmax_test.cc)
target_link_libraries(nn_test PRIVATE reach_nn GTest::gtest_main)
gtest_discover_tests(nn_test PROPERTIES LABELS nn DISCOVERY_TIMEOUT 30)
# Again on the portable kernels: float layers take the AVX2 path where the CPU has it, so the
# Eigen fallback would otherwise go untested on such machines.
gtest_discover_tests(nn_test TEST_PREFIX "generic."
                     PROPERTIES ENVIRONMENT "REACH_SIMD=generic" LABELS nn DISCOVERY_TIMEOUT 30)
# expectFilesThatLieRefused, for every layer whose files are archives (agents, vision models).
add_library(reach_test_archive INTERFACE)
target_include_directories(reach_test_archive INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
