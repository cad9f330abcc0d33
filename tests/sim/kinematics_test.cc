// Pure-Eigen FK against the facts, and Bullet's multibody against pure FK.
#include <gtest/gtest.h>

#include "reach/common/rng.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

TEST(Kinematics, ZeroPoseMatchesTheFacts) {
  const std::vector<double> q(6, 0.0);
  const FkResult fk = hollieFk(q);
  // Facts (model frame) turned by yaw = pi into the world.
  EXPECT_LT((fk.tool.translation() - Eigen::Vector3d(0.0184, 0.40096, 2.02504)).norm(), 1e-4);
  // Shoulder at world (0, 0.4, 1.11).
  EXPECT_LT((fk.link_frames[1].translation() - Eigen::Vector3d(0, 0.4, 1.11)).norm(), 1e-12);
}

TEST(Kinematics, CheckPoseMatchesTheFacts) {
  const std::vector<double> q = {0.5178, -0.9, 1.1781, -0.0345, -0.6, 0};
  const FkResult fk = hollieFk(q);
  EXPECT_LT((fk.tool.translation() - Eigen::Vector3d(0.45121, -0.26021, 1.20282)).norm(), 1e-4);
}

// Bullet's link frames and tool point at the pose it reports, against pure FK at that pose.
void expectBulletMatchesFk(const SimWorld& world) {
  const Observation o = world.observe();
  const FkResult fk = hollieFk(o.q);
  EXPECT_LT((o.end_effector - fk.tool.translation()).norm(), 1e-4);
  std::vector<PosedShape> shapes;
  world.visualShapes(shapes);
  std::size_t k = 0;
  for (std::size_t l = 0; l < hollieModel()->links.size(); ++l) {
    for (const Shape& s : hollieModel()->links[l].visuals) {
      const Eigen::Isometry3d expected = fk.link_frames[l] * s.origin;
      EXPECT_LT((shapes[k].pose.translation() - expected.translation()).norm(), 1e-4) << l;
      EXPECT_TRUE(shapes[k].pose.linear().isApprox(expected.linear(), 1e-4)) << l;
      ++k;
    }
  }
}

TEST(Kinematics, BulletAgreesAtZeroAndTheCheckPose) {
  auto world = makeWorld();
  world->reset({});
  expectBulletMatchesFk(*world);
  const std::vector<double> q = {0.5178, -0.9, 1.1781, -0.0345, -0.6, 0};
  const StepResult r = world->execute(q, TargetKind::kAbsolute);
  expectBulletMatchesFk(*world);
  EXPECT_LT((r.observation.end_effector - Eigen::Vector3d(0.45121, -0.26021, 1.20282)).norm(),
            5e-3);
}

TEST(Kinematics, BulletAgreesAtRandomPoses) {
  SessionOptions o;
  o.timeout_s = 0.05;  // stop mid-motion: any pose will do
  auto world = makeWorld(3, o);
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    world->reset({});
    std::vector<double> q(6);
    for (int j = 0; j < 6; ++j) q[j] = rng.uniform(-1.5, 1.5);
    world->execute(q, TargetKind::kAbsolute);
    expectBulletMatchesFk(*world);
  }
}

}  // namespace
}  // namespace reach::sim
