add_executable(render_test
  blob_position_test.cc
  camera_pose_test.cc
  concurrency_test.cc
  cpu_renderer_test.cc
  default_look_test.cc
  depth_test.cc
  gl_projection_test.cc
  lighting_test.cc
  lighting_validation_test.cc
  png_codec_test.cc
  sensor_effects_test.cc
  shadow_test.cc
  test_scene.cc
  texture_test.cc
  unit_meshes_test.cc
  validation_test.cc)
# Internal headers (projection maths, meshes) are tested without a GL context.
target_include_directories(render_test PRIVATE ${REACH_SOURCE_ROOT}/sim_server/render/src)
target_link_libraries(render_test PRIVATE reach_render opencv_core opencv_imgcodecs
                      GTest::gtest_main Threads::Threads)
gtest_discover_tests(render_test)
