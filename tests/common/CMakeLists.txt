add_executable(common_test action_space_test.cc rng_test.cc atomic_file_test.cc camera_test.cc
                           file_checks_test.cc png_test.cc rpc_security_test.cc utf8_test.cc)
target_link_libraries(common_test PRIVATE reach_common GTest::gtest_main)
gtest_discover_tests(common_test)
