# The vision layer: outline maths and data sets (unit), the extractors on frames that a real
# reach-server renders (integration).
add_executable(vision_test
  appearance_extraction_test.cc
  autoencoder_test.cc
  classical_extractor_test.cc
  cnn_test.cc
  dataset_test.cc
  feasible_region_test.cc
  model_file_values_test.cc
  occlusion_augmenter_test.cc
  silhouette_test.cc)
target_link_libraries(vision_test PRIVATE reach_vision reach_vision_record reach_test_server reach_test_archive
  GTest::gtest_main)
# Small recorded frames (data/*/: data sets of reach-vision dataset, a few frames each).
target_compile_definitions(vision_test PRIVATE REACH_VISION_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(vision_test PROPERTIES TIMEOUT 300)
