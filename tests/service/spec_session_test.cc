// Happy paths of GetSpec and the session RPCs against a real reach-server.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <set>

#include "reach/common/observation_layout.h"
#include "reach/common/version.h"
#include "shared_server.h"

namespace reach::testing {
namespace {

class SessionRpcTest : public SharedServerTest {};

double norm3(const v1::Vec3& a, const v1::Vec3& b) {
  return std::sqrt((a.x() - b.x()) * (a.x() - b.x()) + (a.y() - b.y()) * (a.y() - b.y()) +
                   (a.z() - b.z()) * (a.z() - b.z()));
}

TEST_F(SessionRpcTest, SpecDescribesTheRobotAndTask) {
  const v1::Spec spec = client().spec();
  EXPECT_FALSE(spec.robot_name().empty());
  ASSERT_EQ(spec.joints_size(), 6);
  for (const auto& j : spec.joints()) {
    EXPECT_FALSE(j.name().empty());
    EXPECT_LT(j.lower(), j.upper()) << j.name();
    EXPECT_GT(j.max_effort(), 0.0) << j.name();
    EXPECT_GT(j.max_velocity(), 0.0) << j.name();
    const auto& a = j.axis();
    EXPECT_NEAR(a.x() * a.x() + a.y() * a.y() + a.z() * a.z(), 1.0, 1e-9) << j.name();
  }
  // HoLLiE's shoulder pitch is limited to +-pi/2.
  EXPECT_NEAR(spec.joints(1).upper(), 1.5707963, 1e-6);
  ASSERT_EQ(spec.action_spaces_size(), 3);
  const std::vector<std::string> names{"A1", "A2", "A3"};
  const std::vector<int> dims{3, 4, 6};
  for (int i = 0; i < 3; ++i) {
    const auto& a = spec.action_spaces(i);
    EXPECT_EQ(a.name(), names[i]);
    EXPECT_EQ(a.low_size(), 6);
    EXPECT_EQ(a.high_size(), 6);
    EXPECT_EQ(a.active_joints_size(), dims[i]) << a.name();
  }
  ASSERT_EQ(spec.observation_layout_size(), kObservationSize);
  for (int i = 0; i < kObservationSize; ++i) {
    EXPECT_EQ(spec.observation_layout(i), kObservationLayout[i]);
  }
  EXPECT_EQ(spec.server_version(), kVersion);
  EXPECT_EQ(spec.max_sessions(), 32u);
  EXPECT_DOUBLE_EQ(spec.session_idle_timeout_s(), 600.0);
  EXPECT_GT(spec.max_batch_items(), 0u);
  EXPECT_EQ(spec.camera().width(), 120u);
  EXPECT_EQ(spec.camera().height(), 120u);
  EXPECT_NEAR(spec.camera().fov_y_rad(), 0.52, 1e-12);
  EXPECT_GE(spec.camera().max_width(), spec.camera().width());
  EXPECT_GT(spec.physics().rate_hz(), 0.0);
  EXPECT_GT(spec.physics().timeout_s(), 0.0);
  EXPECT_NEAR(spec.table().cylinder_radius(), 0.0275, 1e-12);
  EXPECT_GT(spec.table().max_corner().x(), spec.table().min_corner().x());
}

TEST_F(SessionRpcTest, CreateResetExecuteObserveClose) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(7);
  EXPECT_TRUE(std::regex_match(id, std::regex("[0-9a-f]{32}"))) << id;

  const v1::Observation reset = client().reset(id);
  ASSERT_EQ(reset.joint_positions_size(), 6);
  for (double q : reset.joint_positions()) EXPECT_NEAR(q, 0.0, 1e-3);
  ASSERT_EQ(reset.flat_size(), 12);
  EXPECT_EQ(reset.episode_step(), 0u);
  EXPECT_NEAR(reset.target().z(), spec.table().target_z(), 1e-6);
  EXPECT_DOUBLE_EQ(reset.flat(3), reset.target().x());
  EXPECT_DOUBLE_EQ(reset.flat(0), reset.end_effector().x());

  const std::vector<double> q{0.5, -0.9, 1.2, 0.0, -0.6, 0.0};
  const v1::StepResult step = client().execute(id, q);
  EXPECT_EQ(step.observation().episode_step(), 1u);
  EXPECT_GT(step.physics_steps(), 0u);
  EXPECT_GT(step.sim_time_s(), 0.0);
  EXPECT_TRUE(step.settled());
  EXPECT_TRUE(step.clamped_joints().empty());
  ASSERT_EQ(step.observation().joint_positions_size(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(step.observation().joint_positions(i), q[i], 0.01) << i;
  EXPECT_NEAR(step.distance(),
              norm3(step.observation().end_effector(), step.observation().target()), 1e-9);

  const v1::Observation seen = client().observe(id);
  EXPECT_EQ(seen.SerializeAsString(), step.observation().SerializeAsString());
  client().close(id);
  v1::ObserveRequest req;
  req.set_session_id(id);
  v1::ObserveResponse resp;
  EXPECT_EQ(client().stub().Observe(Client::context().get(), req, &resp).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(SessionRpcTest, CreateReportsResolvedOptions) {
  v1::CreateSessionRequest req;
  req.set_seed(1);
  req.mutable_options()->set_physics_rate_hz(480.0);
  v1::CreateSessionResponse resp;
  ASSERT_TRUE(client().stub().CreateSession(Client::context().get(), req, &resp).ok());
  EXPECT_DOUBLE_EQ(resp.options().physics_rate_hz(), 480.0);
  EXPECT_DOUBLE_EQ(resp.options().timeout_s(), client().spec().physics().timeout_s());
  EXPECT_EQ(resp.options().default_target_mode(), v1::TARGET_MODE_WHOLE_TABLE);
  client().close(resp.session_id());
}

TEST_F(SessionRpcTest, ExplicitTargetIsPlacedOnTheTable) {
  const std::string id = client().create(3);
  const v1::Observation obs = client().resetAt(id, 0.3, -0.25);
  EXPECT_DOUBLE_EQ(obs.target().x(), 0.3);
  EXPECT_DOUBLE_EQ(obs.target().y(), -0.25);
  EXPECT_NEAR(obs.target().z(), client().spec().table().target_z(), 1e-6);
  client().close(id);
}

TEST_F(SessionRpcTest, FixedTargetModeUsesTheFixedPoint) {
  const std::string id = client().create(3);
  v1::ResetRequest req;
  req.set_session_id(id);
  req.set_target_mode(v1::TARGET_MODE_FIXED);
  v1::ResetResponse resp;
  ASSERT_TRUE(client().stub().Reset(Client::context().get(), req, &resp).ok());
  EXPECT_NEAR(resp.observation().target().x(), 0.45, 1e-9);
  EXPECT_NEAR(resp.observation().target().y(), 0.40, 1e-9);
  client().close(id);
}

TEST_F(SessionRpcTest, DeltaTargetsAddToTheCurrentPose) {
  const std::string id = client().create(5);
  client().reset(id);
  const v1::StepResult first = client().execute(id, {0.2, -0.3, 0.4, 0.1, 0.2, -0.1});
  const std::vector<double> delta{0.1, 0.1, -0.2, 0.0, 0.1, 0.3};
  const v1::StepResult second = client().execute(id, delta, v1::TARGET_KIND_DELTA);
  ASSERT_EQ(second.applied_targets_size(), 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(second.applied_targets(i), first.observation().joint_positions(i) + delta[i], 1e-9)
        << i;
    EXPECT_NEAR(second.observation().joint_positions(i), second.applied_targets(i), 0.01) << i;
  }
  EXPECT_EQ(second.observation().episode_step(), 2u);
  client().close(id);
}

TEST_F(SessionRpcTest, SeveralExecutesPerEpisodeCountSteps) {
  const std::string id = client().create(11);
  client().reset(id);
  for (unsigned k = 1; k <= 4; ++k) {
    const v1::StepResult r = client().execute(id, {0.1 * k, -0.2, 0.3, 0.0, 0.1, 0.0});
    EXPECT_EQ(r.observation().episode_step(), k);
  }
  EXPECT_EQ(client().reset(id).episode_step(), 0u);
  client().close(id);
}

TEST_F(SessionRpcTest, OutOfLimitTargetsAreClampedAndReported) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(2);
  client().reset(id);
  const v1::StepResult r = client().execute(id, {0.0, 3.0, 0.0, 0.0, -4.0, 0.0});
  ASSERT_EQ(r.clamped_joints_size(), 2);
  EXPECT_EQ(r.clamped_joints(0), 1u);
  EXPECT_EQ(r.clamped_joints(1), 4u);
  EXPECT_DOUBLE_EQ(r.applied_targets(1), spec.joints(1).upper());
  EXPECT_DOUBLE_EQ(r.applied_targets(4), spec.joints(4).lower());
  client().close(id);
}

TEST_F(SessionRpcTest, SameSeedSameActionsGiveIdenticalObservations) {
  const std::string a = client().create(1234);
  const std::string b = client().create(1234);
  const std::string c = client().create(4321);
  std::set<double> targets_c;
  for (int e = 0; e < 5; ++e) {
    const v1::Observation ra = client().reset(a);
    const v1::Observation rb = client().reset(b);
    const v1::Observation rc = client().reset(c);
    EXPECT_EQ(ra.SerializeAsString(), rb.SerializeAsString()) << "episode " << e;
    EXPECT_NE(ra.target().x(), rc.target().x()) << "a different seed should differ";
    const std::vector<double> q{0.3 * e - 0.6, -0.5, 0.8, 0.2, 0.4, -0.2};
    const v1::StepResult sa = client().execute(a, q);
    const v1::StepResult sb = client().execute(b, q);
    EXPECT_EQ(sa.SerializeAsString(), sb.SerializeAsString()) << "episode " << e;
  }
  for (const auto& id : {a, b, c}) client().close(id);
}

}  // namespace
}  // namespace reach::testing
