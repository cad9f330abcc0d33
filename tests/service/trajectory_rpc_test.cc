// ExecuteRequest.trajectory_rate_hz over gRPC: the movement comes back sampled, bad rates are
// refused with what to fix (a batch before any item runs), and the Spec places the robot.
#include <gtest/gtest.h>

#include "shared_server.h"

namespace reach::testing {
namespace {

using Trajectory = SharedServerTest;

const std::vector<double> kMove = {0.8, -0.4, 0.9, 0.0, 0.5, 0.0};

v1::ExecuteRequest executeRequest(const std::string& id, double rate_hz) {
  v1::ExecuteRequest req;
  req.set_session_id(id);
  for (double q : kMove) req.add_joint_targets(q);
  req.set_trajectory_rate_hz(rate_hz);
  return req;
}

TEST_F(Trajectory, ExecuteReturnsTheSampledMovement) {
  const std::string id = client().create(3);
  client().resetAt(id, 0.3, 0.1);
  v1::ExecuteResponse resp;
  require("Execute",
          client().stub().Execute(Client::context().get(), executeRequest(id, 30.0), &resp));
  const v1::StepResult& r = resp.result();
  ASSERT_GE(r.trajectory_size(), 3);
  EXPECT_EQ(r.trajectory(0).t(), 0.0);
  EXPECT_NEAR(r.trajectory(1).t(), 1.0 / 30.0, 1e-12);
  const v1::TrajectorySample& last = r.trajectory(r.trajectory_size() - 1);
  EXPECT_NEAR(last.t(), r.sim_time_s(), 1e-12);
  ASSERT_EQ(last.joint_positions_size(), 6);
  for (int j = 0; j < 6; ++j)
    EXPECT_EQ(last.joint_positions(j), r.observation().joint_positions(j));
  EXPECT_EQ(last.end_effector().x(), r.observation().end_effector().x());
  EXPECT_NEAR(last.cylinder().x(), 0.3, 1e-9);  // the ghost marker stays put
  EXPECT_EQ(last.cylinder_axis().z(), 1.0);
  // Without a rate nothing is recorded.
  EXPECT_EQ(client().execute(id, kZero).trajectory_size(), 0);
  client().close(id);
}

TEST_F(Trajectory, BadRateIsRefusedAndTheSessionUntouched) {
  const std::string id = client().create(4);
  client().resetAt(id, 0.3, 0.1);
  v1::ExecuteResponse resp;
  const grpc::Status st =
      client().stub().Execute(Client::context().get(), executeRequest(id, 1e6), &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("trajectory_rate_hz must be in"), std::string::npos)
      << st.error_message();
  EXPECT_EQ(client().observe(id).episode_step(), 0u);
  client().close(id);
}

TEST_F(Trajectory, BatchChecksEveryItemsRateBeforeAnyRuns) {
  const std::string a = client().create(5), b = client().create(6);
  client().resetAt(a, 0.3, 0.1);
  client().resetAt(b, 0.3, 0.1);
  v1::BatchStepRequest req;
  for (const auto& [id, rate] : {std::pair{a, 60.0}, std::pair{b, -5.0}}) {
    v1::BatchItem* item = req.add_items();
    item->set_session_id(id);
    item->set_execute(true);
    *item->mutable_execute_request() = executeRequest("", rate);
  }
  v1::BatchStepResponse resp;
  const grpc::Status st = client().stub().BatchStep(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("items[1].execute_request.trajectory_rate_hz"),
            std::string::npos)
      << st.error_message();
  EXPECT_EQ(client().observe(a).episode_step(), 0u);  // the good item did not run either
  req.mutable_items(1)->mutable_execute_request()->set_trajectory_rate_hz(0.0);
  require("BatchStep", client().stub().BatchStep(Client::context().get(), req, &resp));
  EXPECT_GT(resp.results(0).step().trajectory_size(), 2);
  EXPECT_EQ(resp.results(1).step().trajectory_size(), 0);
  client().close(a);
  client().close(b);
}

TEST_F(Trajectory, SpecPlacesTheRobotBase) {
  const v1::Spec spec = client().spec();
  ASSERT_EQ(spec.robot_base_rotation_size(), 9);
  // The scene turns the model by yaw = pi: x and y flip.
  EXPECT_NEAR(spec.robot_base_rotation(0), -1.0, 1e-12);
  EXPECT_NEAR(spec.robot_base_rotation(4), -1.0, 1e-12);
  EXPECT_NEAR(spec.robot_base_rotation(8), 1.0, 1e-12);
  EXPECT_EQ(spec.robot_base_position().z(), 0.0);
}

}  // namespace
}  // namespace reach::testing
