# Offscreen renderer: EGL + OpenGL 3.3 core, no Bullet, no gRPC.
if(NOT TARGET reach_geometry)
  # Until the core layer defines it: the header-only geometry types and Eigen.
  add_library(reach_geometry INTERFACE)
  target_include_directories(reach_geometry INTERFACE ${REACH_SOURCE_ROOT}/sim_server/core/include)
  target_link_libraries(reach_geometry INTERFACE Eigen3::Eigen)
endif()

add_library(reach_render STATIC
  src/camera_validation.cc
  src/cpu_renderer.cc
  src/egl_context.cc
  src/framebuffer.cc
  src/gl_program.cc
  src/gl_projection.cc
  src/gl_scene_renderer.cc
  src/gl_shadow_pass.cc
  src/lighting_validation.cc
  src/png_codec.cc
  src/renderer.cc
  src/sensor_effects.cc
  src/sensor_normal.cc
  src/shaded_program.cc
  src/shadow_map.cc
  src/surface_texture.cc
  src/threaded_renderer.cc
  src/unit_meshes.cc)
target_include_directories(reach_render PUBLIC include PRIVATE src)
target_link_libraries(reach_render
  PUBLIC reach_common reach_geometry
  PRIVATE OpenGL::EGL OpenGL::OpenGL Threads::Threads JPEG::JPEG)
