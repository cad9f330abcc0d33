// Every malformed request gets its exact status code and a message, changes nothing, and the
// server keeps serving.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "shared_server.h"

namespace reach::testing {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct BadCase {
  std::string name;
  grpc::StatusCode code;
  std::function<grpc::Status(v1::ReachSim::Stub&, const std::string& id)> call;
};

v1::ExecuteRequest executeRequest(const std::string& id, std::vector<double> targets) {
  v1::ExecuteRequest req;
  req.set_session_id(id);
  for (double t : targets) req.add_joint_targets(t);
  return req;
}

BadCase execute(std::string name, grpc::StatusCode code, std::vector<double> targets,
                int kind = 0) {
  return {std::move(name), code, [targets, kind](v1::ReachSim::Stub& s, const std::string& id) {
            auto req = executeRequest(id, targets);
            req.set_kind(static_cast<v1::TargetKind>(kind));
            v1::ExecuteResponse resp;
            return s.Execute(Client::context().get(), req, &resp);
          }};
}

BadCase reset(std::string name, int mode, std::optional<std::array<double, 3>> target) {
  return {std::move(name), grpc::StatusCode::INVALID_ARGUMENT,
          [mode, target](v1::ReachSim::Stub& s, const std::string& id) {
            v1::ResetRequest req;
            req.set_session_id(id);
            req.set_target_mode(static_cast<v1::TargetMode>(mode));
            if (target) {
              req.mutable_target()->set_x((*target)[0]);
              req.mutable_target()->set_y((*target)[1]);
              req.mutable_target()->set_z((*target)[2]);
            }
            v1::ResetResponse resp;
            return s.Reset(Client::context().get(), req, &resp);
          }};
}

BadCase create(std::string name, std::function<void(v1::SessionOptions&)> edit) {
  return {std::move(name), grpc::StatusCode::INVALID_ARGUMENT,
          [edit](v1::ReachSim::Stub& s, const std::string&) {
            v1::CreateSessionRequest req;
            edit(*req.mutable_options());
            v1::CreateSessionResponse resp;
            return s.CreateSession(Client::context().get(), req, &resp);
          }};
}

BadCase camera(std::string name, std::function<void(v1::CameraRequest&)> edit) {
  return {std::move(name), grpc::StatusCode::INVALID_ARGUMENT,
          [edit](v1::ReachSim::Stub& s, const std::string& id) {
            v1::CameraRequest req;
            req.set_session_id(id);
            edit(req);
            v1::CameraResponse resp;
            return s.Camera(Client::context().get(), req, &resp);
          }};
}

BadCase batch(std::string name, grpc::StatusCode code,
              std::function<void(v1::BatchStepRequest&, const std::string& id)> fill) {
  return {std::move(name), code, [fill](v1::ReachSim::Stub& s, const std::string& id) {
            v1::BatchStepRequest req;
            fill(req, id);
            v1::BatchStepResponse resp;
            return s.BatchStep(Client::context().get(), req, &resp);
          }};
}

v1::BatchItem executeItem(const std::string& id, std::vector<double> targets) {
  v1::BatchItem item;
  item.set_session_id(id);
  item.set_execute(true);
  for (double t : targets) item.mutable_execute_request()->add_joint_targets(t);
  return item;
}

std::vector<BadCase> badCases(const v1::Spec& spec) {
  using C = grpc::StatusCode;
  const std::vector<double> ok{0.1, -0.2, 0.3, 0.0, 0.2, 0.0};
  const double off_x = spec.table().max_corner().x() + 0.5;
  std::vector<BadCase> cases{
      execute("five joints", C::INVALID_ARGUMENT, {0, 0, 0, 0, 0}),
      execute("seven joints", C::INVALID_ARGUMENT, {0, 0, 0, 0, 0, 0, 0}),
      execute("no joints", C::INVALID_ARGUMENT, {}),
      execute("NaN target", C::INVALID_ARGUMENT, {0, kNaN, 0, 0, 0, 0}),
      execute("inf target", C::INVALID_ARGUMENT, {0, 0, 0, kInf, 0, 0}),
      execute("-inf delta", C::INVALID_ARGUMENT, {0, 0, 0, 0, 0, -kInf}, 1),
      execute("unknown target kind", C::INVALID_ARGUMENT, ok, 7),
      reset("unknown target mode", 9, std::nullopt),
      reset("explicit without target", 4, std::nullopt),
      reset("explicit NaN target", 4, std::array{kNaN, 0.0, 1.12}),
      reset("explicit inf target", 4, std::array{0.3, kInf, 1.12}),
      reset("NaN target in another mode", 1, std::array{0.0, kNaN, 0.0}),
      reset("explicit target off the table", 4, std::array{off_x, 0.0, 1.12}),
      reset("explicit target far away", 4, std::array{0.1, -1e6, 1.12}),
      create("NaN physics rate", [](auto& o) { o.set_physics_rate_hz(kNaN); }),
      create("physics rate too low", [](auto& o) { o.set_physics_rate_hz(1.0); }),
      create("physics rate too high", [](auto& o) { o.set_physics_rate_hz(1e7); }),
      create("negative timeout", [](auto& o) { o.set_timeout_s(-1.0); }),
      create("huge timeout", [](auto& o) { o.set_timeout_s(1e9); }),
      create("inf timeout", [](auto& o) { o.set_timeout_s(kInf); }),
      create("unknown default mode",
             [](auto& o) { o.set_default_target_mode(static_cast<v1::TargetMode>(17)); }),
      create("explicit default mode",
             [](auto& o) { o.set_default_target_mode(v1::TARGET_MODE_EXPLICIT); }),
      camera("image too wide", [&](auto& r) { r.set_width(spec.camera().max_width() + 1); }),
      camera("image too tall", [&](auto& r) { r.set_height(100000); }),
      camera("absurd aspect",
             [](auto& r) {
               r.set_width(1000);
               r.set_height(10);
             }),
      camera("NaN fov", [](auto& r) { r.set_fov_y_rad(kNaN); }),
      camera("fov beyond pi", [](auto& r) { r.set_fov_y_rad(4.0); }),
      camera("negative fov", [](auto& r) { r.set_fov_y_rad(-0.5); }),
      camera("NaN eye",
             [](auto& r) {
               r.set_custom_pose(true);
               r.mutable_eye()->set_x(kNaN);
               r.mutable_up()->set_x(1);
             }),
      camera("inf look_at without custom pose", [](auto& r) { r.mutable_look_at()->set_z(-kInf); }),
      camera("eye equals look_at",
             [](auto& r) {
               r.set_custom_pose(true);
               r.mutable_eye()->set_z(2);
               r.mutable_look_at()->set_z(2);
               r.mutable_up()->set_x(1);
             }),
      camera("up along the view",
             [](auto& r) {
               r.set_custom_pose(true);
               r.mutable_eye()->set_z(3);
               r.mutable_up()->set_z(1);
             }),
      camera("unknown encoding",
             [](auto& r) { r.set_encoding(static_cast<v1::ImageEncoding>(5)); }),
      batch("empty batch", C::INVALID_ARGUMENT, [](auto&, const std::string&) {}),
      batch("duplicate session", C::INVALID_ARGUMENT,
            [ok](auto& r, const std::string& id) {
              *r.add_items() = executeItem(id, ok);
              *r.add_items() = executeItem(id, ok);
            }),
      batch("too many items", C::INVALID_ARGUMENT,
            [ok, n = spec.max_batch_items()](auto& r, const std::string& id) {
              for (unsigned i = 0; i <= n; ++i)
                *r.add_items() = executeItem(id + std::to_string(i), ok);
            }),
      batch("item that does nothing", C::INVALID_ARGUMENT,
            [](auto& r, const std::string& id) { r.add_items()->set_session_id(id); }),
      batch("item with five joints", C::INVALID_ARGUMENT,
            [](auto& r, const std::string& id) {
              *r.add_items() = executeItem(id, {0, 0, 0, 0, 0});
            }),
      batch("item with NaN", C::INVALID_ARGUMENT,
            [](auto& r, const std::string& id) {
              *r.add_items() = executeItem(id, {0, 0, kNaN, 0, 0, 0});
            }),
      batch("item with bad reset", C::INVALID_ARGUMENT,
            [ok](auto& r, const std::string& id) {
              auto item = executeItem(id, ok);
              item.set_reset(true);
              item.mutable_reset_request()->set_target_mode(v1::TARGET_MODE_EXPLICIT);
              *r.add_items() = item;
            }),
      batch("item with unknown session after a good one", C::NOT_FOUND,
            [ok](auto& r, const std::string& id) {
              *r.add_items() = executeItem(id, ok);
              *r.add_items() = executeItem("0123456789abcdef0123456789abcdef", ok);
            }),
      batch("item with empty session id", C::INVALID_ARGUMENT,
            [ok](auto& r, const std::string&) { *r.add_items() = executeItem("", ok); }),
  };
  return cases;
}

class BadInputTest : public SharedServerTest {};

TEST_F(BadInputTest, EveryMalformedRequestIsRejectedAndChangesNothing) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(99);
  client().reset(id);
  client().execute(id, {0.2, -0.4, 0.6, 0.1, 0.3, -0.1});
  const std::string bystander = client().create(98);
  client().reset(bystander);
  const v1::Observation before = client().observe(id);
  const v1::Observation bystander_before = client().observe(bystander);

  for (const auto& c : badCases(spec)) {
    SCOPED_TRACE(c.name);
    const grpc::Status st = c.call(client().stub(), id);
    EXPECT_EQ(st.error_code(), c.code) << st.error_message();
    EXPECT_FALSE(st.error_message().empty());
    EXPECT_EQ(client().observe(id).SerializeAsString(), before.SerializeAsString());
    EXPECT_EQ(client().spec().robot_name(), spec.robot_name());
  }
  EXPECT_EQ(client().observe(bystander).SerializeAsString(), bystander_before.SerializeAsString());
  client().close(id);
  client().close(bystander);
}

TEST_F(BadInputTest, WrongJointCountMessageSaysWhatToFix) {
  const std::string id = client().create(1);
  client().reset(id);
  v1::ExecuteResponse resp;
  const auto st =
      client().stub().Execute(Client::context().get(), executeRequest(id, {0, 0, 0, 0, 0}), &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("has 5 values"), std::string::npos) << st.error_message();
  EXPECT_NE(st.error_message().find("6 joints"), std::string::npos) << st.error_message();
  client().close(id);
}

TEST_F(BadInputTest, ExecuteBeforeResetIsAFailedPrecondition) {
  const std::string id = client().create(1);
  const v1::Observation before = client().observe(id);
  v1::ExecuteResponse resp;
  auto st = client().stub().Execute(Client::context().get(), executeRequest(id, kZero), &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(st.error_message().find("Reset"), std::string::npos) << st.error_message();

  v1::BatchStepRequest batch;
  *batch.add_items() = executeItem(id, kZero);
  v1::BatchStepResponse batch_resp;
  st = client().stub().BatchStep(Client::context().get(), batch, &batch_resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(client().observe(id).SerializeAsString(), before.SerializeAsString());

  // The item's own reset satisfies the precondition.
  batch.mutable_items(0)->set_reset(true);
  EXPECT_TRUE(client().stub().BatchStep(Client::context().get(), batch, &batch_resp).ok());
  client().close(id);
}

TEST_F(BadInputTest, UnknownSessionsAreNotFoundInEveryRpc) {
  const std::string unknown = "00000000000000000000000000000000";
  grpc::Status st;
  {
    v1::ObserveRequest r;
    r.set_session_id(unknown);
    v1::ObserveResponse resp;
    st = client().stub().Observe(Client::context().get(), r, &resp);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_NE(st.error_message().find("unknown"), std::string::npos) << st.error_message();
  }
  {
    v1::ResetRequest r;
    r.set_session_id(unknown);
    v1::ResetResponse resp;
    EXPECT_EQ(client().stub().Reset(Client::context().get(), r, &resp).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::ExecuteResponse resp;
    EXPECT_EQ(client()
                  .stub()
                  .Execute(Client::context().get(), executeRequest(unknown, kZero), &resp)
                  .error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::CameraRequest r;
    r.set_session_id(unknown);
    v1::CameraResponse resp;
    EXPECT_EQ(client().stub().Camera(Client::context().get(), r, &resp).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::CloseSessionRequest r;
    r.set_session_id(unknown);
    v1::CloseSessionResponse resp;
    EXPECT_EQ(client().stub().CloseSession(Client::context().get(), r, &resp).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::ObserveRequest r;  // empty id: malformed rather than unknown
    v1::ObserveResponse resp;
    EXPECT_EQ(client().stub().Observe(Client::context().get(), r, &resp).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
}

// An id of 100 kB is malformed, not unknown, and the reply does not carry it back.
TEST_F(BadInputTest, OversizedSessionIdsAreInvalidAndNotEchoed) {
  const std::string huge(100000, 'f');
  const auto expectInvalid = [](const grpc::Status& st, const std::string& rpc) {
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << rpc;
    EXPECT_NE(st.error_message().find("session_id has 100000 bytes"), std::string::npos)
        << rpc << ": " << st.error_message().substr(0, 200);
    EXPECT_LT(st.error_message().size(), 200u) << rpc;
  };
  {
    v1::ObserveRequest r;
    r.set_session_id(huge);
    v1::ObserveResponse resp;
    expectInvalid(client().stub().Observe(Client::context().get(), r, &resp), "Observe");
  }
  {
    v1::CloseSessionRequest r;
    r.set_session_id(huge);
    v1::CloseSessionResponse resp;
    expectInvalid(client().stub().CloseSession(Client::context().get(), r, &resp), "Close");
  }
  {
    v1::BatchStepRequest r;
    auto* item = r.add_items();
    item->set_session_id(huge);
    item->set_reset(true);
    v1::BatchStepResponse resp;
    const grpc::Status st = client().stub().BatchStep(Client::context().get(), r, &resp);
    expectInvalid(st, "BatchStep");
    EXPECT_NE(st.error_message().find("items[0].session_id"), std::string::npos);
  }
}

}  // namespace
}  // namespace reach::testing
