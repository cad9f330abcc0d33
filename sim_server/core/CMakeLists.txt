# Geometry types only (the renderer needs them without Bullet).
add_library(reach_geometry INTERFACE)
target_include_directories(reach_geometry INTERFACE include)
target_link_libraries(reach_geometry INTERFACE Eigen3::Eigen)

# Simulation core: URDF, scene, Bullet world. Bullet stays private (pimpl in SimWorld).
add_library(reach_sim STATIC
  src/appearance.cc
  src/bullet_shapes.cc
  src/clutter_bodies.cc
  src/joint_servo.cc
  src/kinematics.cc
  src/robot_model.cc
  src/scene_config.cc
  src/sim_world.cc
  src/target_spawn.cc)
target_include_directories(reach_sim PUBLIC include PRIVATE src)
target_link_libraries(reach_sim
  PUBLIC reach_geometry reach_common
  PRIVATE PkgConfig::BULLET urdfdom::urdfdom_model yaml-cpp tinyxml)
# Where robots/ lives in the source tree; REACH_ROBOTS_DIR in the environment overrides it.
target_compile_definitions(reach_sim PRIVATE REACH_ROBOTS_DIR="${REACH_SOURCE_ROOT}/robots")
