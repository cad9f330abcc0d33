#include "reach/sim/robot_model.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "reach/sim/kinematics.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using testing::hollieModel;
constexpr double kPi = std::numbers::pi;

Eigen::Isometry3d tf(const Eigen::Vector3d& xyz, double roll, double pitch, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = xyz;
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

std::string testArmPath() { return std::string(REACH_SIM_TEST_DATA) + "/test_arm.urdf"; }

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(HollieModel, SixRevoluteJointsWithTheFactsLimitsAndAxes) {
  const RobotModel& m = *hollieModel();
  ASSERT_EQ(m.dof(), 6);
  ASSERT_EQ(m.links.size(), 7u);
  const double limits[6] = {kPi, 1.5707963, 2.748893572, kPi, 2.617993878, kPi};
  const double velocity[6] = {10, 1, 10, 10, 1, 1};
  for (int i = 0; i < 6; ++i) {
    const JointDesc& j = m.joints[i];
    EXPECT_EQ(j.name, "joint" + std::to_string(i + 1));
    EXPECT_NEAR(j.upper, limits[i], 1e-8) << j.name;
    EXPECT_NEAR(j.lower, -limits[i], 1e-8) << j.name;
    EXPECT_DOUBLE_EQ(j.velocity, velocity[i]) << j.name;
    EXPECT_DOUBLE_EQ(j.effort, 1000.0);
    EXPECT_NEAR(j.axis.norm(), 1.0, 1e-12);
  }
  // Pitch axes are turned 3 degrees about z; joint 3 and 5 point the other way.
  EXPECT_NEAR(m.joints[1].axis.x(), std::cos(3 * kPi / 180), 1e-5);
  EXPECT_NEAR(m.joints[1].axis.y(), std::sin(3 * kPi / 180), 1e-5);
  EXPECT_NEAR(m.joints[2].axis.x(), -std::cos(3 * kPi / 180), 1e-5);
  EXPECT_NEAR(m.joints[0].axis.z(), 1.0, 1e-12);
  // Base mount (fixed) merged: joint 1 sits 0.11 above the arm base at model (0, -0.4, 1.0).
  EXPECT_TRUE(m.joints[0].origin.translation().isApprox(Eigen::Vector3d(0, -0.4, 1.11), 1e-12));
  EXPECT_NEAR(m.joints[2].origin.translation().z(), 0.35, 1e-12);
  EXPECT_NEAR(m.joints[4].origin.translation().z(), 0.305, 1e-12);
}

TEST(HollieModel, MassesAndHandMergedIntoLinkSix) {
  const RobotModel& m = *hollieModel();
  const double masses[6] = {0.29364, 1.68311, 2.1, 1.68311, 0.807, 0.819};
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(m.links[i + 1].mass, masses[i], 1e-9);
  EXPECT_NEAR(m.links[6].mass, 0.819 + 0.1, 1e-9);  // palm 0.06 + four fingers 0.01
  EXPECT_GT(m.links[6].visuals.size(), 4u);         // link, palm and fingers
  for (const auto& l : m.links) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(l.inertia);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << l.name;
    for (const auto& v : l.visuals) EXPECT_LT(v.rgba[2], v.rgba[0] + 0.1) << "no blue on the arm";
  }
  // Tool = middle finger point: flange (0.1 above joint 6) + (-0.0131, -0.0007, 0.160).
  EXPECT_EQ(m.tool_frame, "ee");
  EXPECT_NEAR((m.tool_offset.translation() - Eigen::Vector3d(-0.0131, -0.0007, 0.26)).norm(), 0.0,
              1e-3);
}

TEST(TestArm, LoaderIsGenericAndFkMatchesHandComputedChain) {
  const auto m = loadRobotModel(testArmPath(), "tip");
  ASSERT_EQ(m->dof(), 2);
  ASSERT_EQ(m->links.size(), 3u);
  EXPECT_EQ(m->links[1].name, "link1");
  EXPECT_TRUE(m->joints[0].axis.isApprox(Eigen::Vector3d::UnitZ()));  // normalised from (0,0,2)
  EXPECT_DOUBLE_EQ(m->joints[0].lower, -1.0);
  EXPECT_DOUBLE_EQ(m->joints[0].upper, 1.2);
  EXPECT_DOUBLE_EQ(m->joints[1].lower, -kPi);  // continuous
  EXPECT_DOUBLE_EQ(m->joints[1].upper, kPi);
  // The bracket merges into link1: mass, COM (parallel axis), its sphere collider.
  EXPECT_DOUBLE_EQ(m->links[1].mass, 1.5);
  const Eigen::Vector3d bracket_com(0.1, -0.1 * std::sin(0.2), 0.05 + 0.1 * std::cos(0.2));
  const Eigen::Vector3d com = (Eigen::Vector3d(0, 0, 0.1) + 0.5 * bracket_com) / 1.5;
  EXPECT_TRUE(m->links[1].inertial_origin.translation().isApprox(com, 1e-12));
  ASSERT_EQ(m->links[1].collisions.size(), 1u);
  EXPECT_EQ(m->links[1].collisions[0].type, Shape::Type::kSphere);
  ASSERT_EQ(m->links[1].visuals.size(), 1u);
  EXPECT_FLOAT_EQ(m->links[1].visuals[0].rgba[0], 0.9f);

  const double q[2] = {0.7, -1.1};
  const Eigen::Isometry3d world = tf({1, 2, 3}, 0, 0, 0.5);
  const FkResult fk = forwardKinematics(*m, world, q);
  const Eigen::Isometry3d expected_tool =
      world * tf({0, 0, 0.2}, 0, 0, 0.3) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
      tf({0.1, 0, 0.05}, 0.2, 0, 0) * tf({0, 0, 0.3}, kPi / 2, 0, 0) *
      Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitY()) * tf({0.25, 0, 0}, 0, 0, 0);
  EXPECT_LT((fk.tool.translation() - expected_tool.translation()).norm(), 1e-12);
  EXPECT_TRUE(fk.tool.linear().isApprox(expected_tool.linear(), 1e-12));
}

void expectParseError(const std::string& xml, const std::string& fragment,
                      const std::string& tool = "tip") {
  try {
    parseRobotModel(xml, tool);
    FAIL() << "expected an error mentioning '" << fragment << "'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(RobotModelErrors, MalformedXml) {
  expectParseError("<robot name='x'><link name='a'></robot", "malformed");
}

TEST(RobotModelErrors, Prismatic) {
  const std::string xml = readFile(testArmPath());
  expectParseError(replaced(xml, "type=\"continuous\"", "type=\"prismatic\""), "unsupported type");
}

TEST(RobotModelErrors, BranchingMovingJoints) {
  std::string xml = readFile(testArmPath());
  xml = replaced(xml, "</robot>", R"(
  <joint name="j_extra" type="revolute">
    <parent link="link1"/><child link="other"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="other"><inertial><mass value="0.1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
</robot>)");
  expectParseError(xml, "not a serial chain");
}

// A joint that closes a loop (fuzz/corpus/urdf/loop_leak.urdf made urdfdom leak the ring of
// links it had built): refused before urdfdom sees it.
TEST(RobotModelErrors, LoopOrTwoParents) {
  const std::string xml = readFile(testArmPath());
  expectParseError(replaced(xml, "<parent link=\"link1\"/><child link=\"bracket\"/>",
                            "<parent link=\"tip\"/><child link=\"bracket\"/>"),
                   "loop");
  expectParseError(replaced(xml, "<parent link=\"link2\"/><child link=\"tip\"/>",
                            "<parent link=\"link2\"/><child link=\"link1\"/>"),
                   "child of two joints");
}

TEST(RobotModelErrors, MissingToolFrame) {
  expectParseError(readFile(testArmPath()), "not found", "no_such_frame");
}

TEST(RobotModelErrors, MeshGeometry) {
  const std::string xml = readFile(testArmPath());
  expectParseError(replaced(xml, "<sphere radius=\"0.04\"/>", "<mesh filename=\"arm.stl\"/>"),
                   "mesh");
}

// urdfdom refuses NaN, inf and overflow in the text but takes any finite number: negative
// masses, limits of 1e300 rad and origins whose sum overflows are Reach's to refuse.
TEST(RobotModelErrors, ValuesOutOfRangeAreRefusedNamingTheElement) {
  const std::string xml = readFile(testArmPath());
  expectParseError(replaced(xml, "<mass value=\"0.5\"/>", "<mass value=\"-0.5\"/>"),
                   "link 'bracket': negative mass or principal moment of inertia");
  expectParseError(replaced(xml, "iyy=\"0.01\"", "iyy=\"-0.01\""), "link 'link1': negative");
  expectParseError(
      replaced(xml, "lower=\"-1.0\" upper=\"1.2\"", "lower=\"-1e300\" upper=\"1e300\""),
      "joint 'j1': limits beyond +-1e4 rad");
  expectParseError(
      replaced(xml, "<limit lower=\"-1.0\"", "<dynamics damping=\"-3\"/><limit lower=\"-1.0\""),
      "joint 'j1': negative damping or friction");
  expectParseError(replaced(xml, "<axis xyz=\"0 0 2\"/>", "<axis xyz=\"1e308 1e308 0\"/>"),
                   "joint 'j1' has an axis too long to normalise");
  // Each finite, their sum (the bracket merged into link1) is not.
  expectParseError(replaced(replaced(xml, "<origin xyz=\"0.1 0 0.05\" rpy=\"0.2 0 0\"/>",
                                     "<origin xyz=\"1.7e308 0 0.05\" rpy=\"0.2 0 0\"/>"),
                            "<origin xyz=\"0 0 0.1\"/>\n      <geometry><sphere",
                            "<origin xyz=\"1.7e308 0 0.1\"/>\n      <geometry><sphere"),
                   "overflows");
}

TEST(RobotModelErrors, FoldersAndDevicesAreNotRead) {
  for (const char* not_a_file : {"/tmp", "/dev/zero"}) {
    try {
      loadRobotModel(not_a_file);
      ADD_FAILURE() << not_a_file;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(not_a_file) + ": not a regular file"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(RobotModelErrors, MissingFileNamesThePath) {
  try {
    loadRobotModel("/nonexistent/robot.urdf");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace reach::sim
