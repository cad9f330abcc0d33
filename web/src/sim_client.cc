#include "reach/web/sim_client.h"

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "reach/common/rpc_channel.h"
#include "reach/v1/reach.grpc.pb.h"

namespace reach::web {
namespace v1 = reach::v1;
using nlohmann::json;

namespace {

json xyz(const v1::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)) of a row-major rotation.
json rpyOf(const google::protobuf::RepeatedField<double>& r) {
  if (r.size() != 9) return json::array({0.0, 0.0, 0.0});
  return json::array(
      {std::atan2(r[7], r[8]), std::asin(std::clamp(-r[6], -1.0, 1.0)), std::atan2(r[3], r[0])});
}

json specJson(const v1::Spec& s) {
  json joints = json::array();
  for (const auto& j : s.joints())
    joints.push_back({{"name", j.name()}, {"lower", j.lower()}, {"upper", j.upper()}});
  json spaces = json::array();
  for (const auto& a : s.action_spaces()) {
    spaces.push_back({{"name", a.name()},
                      {"description", a.description()},
                      {"low", std::vector<double>(a.low().begin(), a.low().end())},
                      {"high", std::vector<double>(a.high().begin(), a.high().end())}});
  }
  const auto& t = s.table();
  const auto& c = s.camera();
  return {{"robot", s.robot_name()},
          {"server_version", s.server_version()},
          {"joints", joints},
          {"action_spaces", spaces},
          {"table",
           {{"surface_z", t.surface_z()},
            {"min_corner", xyz(t.min_corner())},
            {"max_corner", xyz(t.max_corner())},
            {"target_z", t.target_z()},
            {"cylinder_radius", t.cylinder_radius()},
            {"cylinder_length", t.cylinder_length()},
            {"base_exclusion_centre", xyz(t.base_exclusion_centre())},
            {"base_exclusion_radius", t.base_exclusion_radius()}}},
          {"camera",
           {{"width", c.width()},
            {"height", c.height()},
            {"fov_y_rad", c.fov_y_rad()},
            {"eye", xyz(c.eye())},
            {"look_at", xyz(c.look_at())},
            {"up", xyz(c.up())}}},
          {"robot_base",
           {{"xyz", xyz(s.robot_base_position())},
            {"rpy", rpyOf(s.robot_base_rotation())},
            {"rotation", std::vector<double>(s.robot_base_rotation().begin(),
                                             s.robot_base_rotation().end())}}}};
}

}  // namespace

struct SimClient::Impl {
  std::string address;
  rpc::ClientSecurity security;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::ReachSim::Stub> stub;
  std::mutex mu;  // the cached spec and the camera session
  std::optional<v1::Spec> spec;
  std::string session;

  template <class Req, class Resp, class Call>
  Resp call(const char* what, const Req& req, Call method) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    rpc::authorize(ctx, security);
    Resp resp;
    const grpc::Status st = (stub.get()->*method)(&ctx, req, &resp);
    if (!st.ok()) {
      throw ServerError(std::string("reach-server at ") + address + ": " + what + " failed (" +
                        st.error_message() + ")");
    }
    return resp;
  }

  const v1::Spec& fetchSpec() {
    if (!spec)
      spec = call<v1::GetSpecRequest, v1::Spec>("GetSpec", {}, &v1::ReachSim::Stub::GetSpec);
    return *spec;
  }

  // reach-web's own session (recreated when the server forgot it).
  std::string cameraSession(bool fresh) {
    if (fresh || session.empty()) {
      v1::CreateSessionRequest req;
      req.set_seed(1);
      session = call<v1::CreateSessionRequest, v1::CreateSessionResponse>(
                    "CreateSession", req, &v1::ReachSim::Stub::CreateSession)
                    .session_id();
    }
    return session;
  }

  std::string topView(double x, double y, const std::vector<double>& q, bool fresh) {
    v1::ResetRequest reset;
    reset.set_session_id(cameraSession(fresh));
    reset.set_target_mode(v1::TARGET_MODE_EXPLICIT);
    reset.mutable_target()->set_x(x);
    reset.mutable_target()->set_y(y);
    call<v1::ResetRequest, v1::ResetResponse>("Reset", reset, &v1::ReachSim::Stub::Reset);
    v1::ExecuteRequest exec;
    exec.set_session_id(session);
    for (double v : q) exec.add_joint_targets(v);
    call<v1::ExecuteRequest, v1::ExecuteResponse>("Execute", exec, &v1::ReachSim::Stub::Execute);
    v1::CameraRequest cam;
    cam.set_session_id(session);
    cam.set_encoding(v1::IMAGE_ENCODING_PNG);
    return call<v1::CameraRequest, v1::CameraResponse>("Camera", cam, &v1::ReachSim::Stub::Camera)
        .rgb();
  }
};

SimClient::SimClient(std::string address, rpc::ClientSecurity security)
    : impl_(std::make_unique<Impl>()) {
  impl_->address = std::move(address);
  impl_->security = std::move(security);
  impl_->channel = rpc::makeChannel(impl_->address, impl_->security);
  impl_->stub = v1::ReachSim::NewStub(impl_->channel);
}

SimClient::~SimClient() = default;

json SimClient::spec() {
  std::lock_guard lock(impl_->mu);
  return specJson(impl_->fetchSpec());
}

TableArea SimClient::table() {
  std::lock_guard lock(impl_->mu);
  const v1::TableSpec& t = impl_->fetchSpec().table();
  return {t.min_corner().x(),
          t.max_corner().x(),
          t.min_corner().y(),
          t.max_corner().y(),
          t.surface_z(),
          t.target_z(),
          t.base_exclusion_centre().x(),
          t.base_exclusion_centre().y(),
          t.base_exclusion_radius()};
}

bool SimClient::up() {
  // A call of its own: the cached Spec stays (the page asks this every few seconds).
  try {
    impl_->call<v1::GetSpecRequest, v1::Spec>("GetSpec", {}, &v1::ReachSim::Stub::GetSpec);
    return true;
  } catch (const ServerError&) {
    return false;
  }
}

std::string SimClient::topViewPng(double x, double y, const std::vector<double>& q) {
  std::lock_guard lock(impl_->mu);
  try {
    return impl_->topView(x, y, q, false);
  } catch (const ServerError&) {
    // The session expired or the server restarted: once more on a new one.
    return impl_->topView(x, y, q, true);
  }
}

}  // namespace reach::web
