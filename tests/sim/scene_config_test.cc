// Scene YAML: the shipped scene's values and error messages that name file and key.
#include "reach/sim/scene_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

namespace reach::sim {
namespace {

std::string shippedScene() {
  std::ifstream in(defaultSceneFile());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SceneConfig, ShippedSceneHasTheFactsValues) {
  const auto s = loadSceneConfig(defaultSceneFile());
  EXPECT_TRUE(std::filesystem::exists(s->robot_urdf));
  EXPECT_EQ(s->tool_frame, "ee");
  EXPECT_NEAR(s->table.surfaceZ(), 1.0625, 1e-12);
  EXPECT_DOUBLE_EQ(s->cylinder.radius, 0.0275);
  EXPECT_DOUBLE_EQ(s->cylinder.length, 0.115);
  EXPECT_DOUBLE_EQ(s->physics.rate_hz, 240);
  EXPECT_DOUBLE_EQ(s->physics.timeout_s, 5);
  EXPECT_DOUBLE_EQ(s->spawn.x_min, -0.44);
  EXPECT_DOUBLE_EQ(s->spawn.y_max, 0.44);
  EXPECT_EQ(s->camera.width, 120);
  EXPECT_DOUBLE_EQ(s->camera.fov_y, 0.52);
  // yaw = pi: model x -> world -x.
  EXPECT_TRUE((s->world_from_base.linear() * Eigen::Vector3d::UnitX())
                  .isApprox(-Eigen::Vector3d::UnitX(), 1e-12));
}

TEST(SceneConfig, RobotsDirFromTheEnvironment) {
  ::setenv("REACH_ROBOTS_DIR", "/opt/reach/robots", 1);
  EXPECT_EQ(defaultSceneFile(), "/opt/reach/robots/hollie/scene.yaml");
  ::unsetenv("REACH_ROBOTS_DIR");
  EXPECT_NE(defaultSceneFile(), "/opt/reach/robots/hollie/scene.yaml");
}

// Writes the shipped scene with one edit beside the URDF and expects an error naming `key`.
void expectError(const std::string& from, const std::string& to, const std::string& key) {
  std::string text = shippedScene();
  const auto pos = text.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  text.replace(pos, from.size(), to);
  const auto path = std::filesystem::path(defaultSceneFile()).parent_path() /
                    (".scene_test_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << text;
  try {
    loadSceneConfig(path.string());
    ADD_FAILURE() << "accepted " << to;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(key), std::string::npos) << msg;
  }
  std::filesystem::remove(path);
}

TEST(SceneConfig, ErrorsNameFileAndKey) {
  expectError("rate_hz: 240", "rate_hz: fast", "physics.rate_hz");
  expectError("rate_hz: 240", "rate_hz: 5000", "physics.rate_hz");
  expectError("radius: 0.0275", "radius: -1", "cylinder.radius");
  expectError("urdf: hollie.urdf", "urdf: missing.urdf", "robot.urdf");
  expectError("gravity: 9.81", "gravty: 9.81", "physics.gravty");
  expectError("x: [-0.44, 0.48]", "x: [0.48, -0.44]", "spawn.whole_table.x");
  expectError("x: [-0.44, 0.48]", "x: [-0.44, 0.9]", "spawn.whole_table");
  expectError("target_z: 1.12", "target_z: 1.3", "spawn.target_z");
  expectError("up: [1.0, 0.0, 0.0]", "up: [0.0, 0.0, 1.0]", "camera");
  expectError("width: 120", "width: 4096", "camera.width");
  expectError("eye: [0.0, 0.0, 3.0]", "eye: [0.0, 0.0]", "camera.eye");
}

TEST(SceneConfig, ServoKeysAreReadAndChecked) {
  const auto s = loadSceneConfig(defaultSceneFile());
  EXPECT_TRUE(s->physics.servo_feed_forward);
  EXPECT_EQ(s->physics.solver_iterations, 10);
  EXPECT_EQ(s->physics.free_solver_iterations, 3);
  EXPECT_DOUBLE_EQ(s->physics.contact_stall_s, 0.05);
  EXPECT_DOUBLE_EQ(s->physics.contact_stall_progress, 0.001);
  expectError("free_solver_iterations: 3 ", "free_solver_iterations: 0 ",
              "physics.free_solver_iterations");
  expectError("contact_stall_s: 0.05", "contact_stall_s: -1", "physics.contact_stall_s");
  expectError("servo_feed_forward: true", "servo_feed_forward: maybe",
              "physics.servo_feed_forward");
}

// A session may ask for max_rate_hz over max_timeout_s in one Execute: 1e9 Hz over 30 s was
// 3e10 physics steps, past what the step counter (an int) holds.
TEST(SceneConfig, SessionLimitsAreBounded) {
  expectError("max_rate_hz: 2000", "max_rate_hz: 1e9", "physics.limits.max_rate_hz");
  expectError("max_timeout_s: 30", "max_timeout_s: 1e6", "physics.limits.max_timeout_s");
  expectError("min_rate_hz: 60", "min_rate_hz: 0.001", "physics.limits.min_rate_hz");
}

TEST(SceneConfig, MissingAndMalformedFiles) {
  EXPECT_THROW(loadSceneConfig("/nonexistent/scene.yaml"), std::runtime_error);
  // A folder, or a device that never ends, is not read.
  for (const char* not_a_file : {"/tmp", "/dev/zero"}) {
    try {
      loadSceneConfig(not_a_file);
      ADD_FAILURE() << not_a_file;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  expectError("urdf: hollie.urdf", "urdf: /tmp", "robot.urdf");
  expectError("robot:", "robot: [", "<file>");
}

}  // namespace
}  // namespace reach::sim
