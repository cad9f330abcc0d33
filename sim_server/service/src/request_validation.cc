#include "request_validation.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "appearance_convert.h"
#include "proto_convert.h"

namespace reach::service {
namespace {

constexpr std::size_t kMaxSessionIdBytes = 64;
constexpr double kMaxAspect = 8.0;
constexpr double kMinFov = 0.01;
constexpr double kMaxFov = 3.0;  // < pi: a pinhole cannot see half the sphere

std::string join(std::string_view prefix, std::string_view name) {
  if (prefix.empty()) return std::string(name);
  std::string out(prefix);
  out += '.';
  out += name;
  return out;
}

// A field's name, only spelled out when a message needs it: validation of a valid request
// must not allocate.
struct Name {
  std::string_view prefix;
  std::string_view field;
  std::string str() const { return join(prefix, field); }
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

grpc::Status checkFinite(double v, const Name& name, std::string_view suffix = {}) {
  if (std::isfinite(v)) return grpc::Status::OK;
  return invalidArgument(name.str() + std::string(suffix) + " is " + num(v) +
                         "; it must be a finite number");
}

grpc::Status checkVec3(const v1::Vec3& v, const Name& name) {
  for (auto [value, axis] : {std::pair{v.x(), ".x"}, {v.y(), ".y"}, {v.z(), ".z"}}) {
    if (auto st = checkFinite(value, name, axis); !st.ok()) return st;
  }
  return grpc::Status::OK;
}

grpc::Status parseTargetMode(int value, const Name& name, sim::TargetMode* out) {
  switch (value) {
    case v1::TARGET_MODE_UNSPECIFIED:
      *out = sim::TargetMode::kDefault;
      return grpc::Status::OK;
    case v1::TARGET_MODE_WHOLE_TABLE:
      *out = sim::TargetMode::kWholeTable;
      return grpc::Status::OK;
    case v1::TARGET_MODE_HALF_TABLE:
      *out = sim::TargetMode::kHalfTable;
      return grpc::Status::OK;
    case v1::TARGET_MODE_FIXED:
      *out = sim::TargetMode::kFixed;
      return grpc::Status::OK;
    case v1::TARGET_MODE_EXPLICIT:
      *out = sim::TargetMode::kExplicit;
      return grpc::Status::OK;
    default:
      return invalidArgument(name.str() + " has the unknown value " + std::to_string(value) +
                             "; use a TargetMode (0..4)");
  }
}

grpc::Status parsePlacement(int value, const Name& name, sim::CylinderPlacement* out) {
  switch (value) {
    case v1::CYLINDER_PLACEMENT_UPRIGHT:
      *out = sim::CylinderPlacement::kUpright;
      return grpc::Status::OK;
    case v1::CYLINDER_PLACEMENT_ON_SIDE:
      *out = sim::CylinderPlacement::kOnSide;
      return grpc::Status::OK;
    default:
      return invalidArgument(
          name.str() + " has the unknown value " + std::to_string(value) +
          "; use CYLINDER_PLACEMENT_UPRIGHT (0) or CYLINDER_PLACEMENT_ON_SIDE (1)");
  }
}

grpc::Status checkRate(double rate, const sim::PhysicsConfig& p) {
  if (auto st = checkFinite(rate, {"", "options.physics_rate_hz"}); !st.ok()) return st;
  if (rate != 0.0 && (rate < p.min_rate_hz || rate > p.max_rate_hz)) {
    return invalidArgument("options.physics_rate_hz is " + num(rate) + "; use 0 (default " +
                           num(p.rate_hz) + ") or a rate in [" + num(p.min_rate_hz) + ", " +
                           num(p.max_rate_hz) + "] Hz");
  }
  return grpc::Status::OK;
}

grpc::Status checkTimeout(double timeout, const sim::PhysicsConfig& p) {
  if (auto st = checkFinite(timeout, {"", "options.timeout_s"}); !st.ok()) return st;
  if (timeout < 0.0 || timeout > p.max_timeout_s) {
    return invalidArgument("options.timeout_s is " + num(timeout) + "; use 0 (default " +
                           num(p.timeout_s) + ") or a time in (0, " + num(p.max_timeout_s) + "] s");
  }
  return grpc::Status::OK;
}

grpc::Status checkOnTable(const v1::Vec3& target, const sim::SceneConfig& scene, const Name& name) {
  // The core's rule, checked here too so that a batch is rejected before any item runs.
  const sim::TargetArea area = sim::targetArea(scene);
  if (!area.contains(target.x(), target.y())) {
    return invalidArgument(name.str() + " (" + num(target.x()) + ", " + num(target.y()) +
                           ") is off the table; x must lie in [" + num(area.x_min) + ", " +
                           num(area.x_max) + "] and y in [" + num(area.y_min) + ", " +
                           num(area.y_max) + "]");
  }
  return grpc::Status::OK;
}

grpc::Status checkImageSize(unsigned width, unsigned height, const sim::SceneConfig& scene,
                            CameraParams* out) {
  if (width > static_cast<unsigned>(scene.max_camera_width) ||
      height > static_cast<unsigned>(scene.max_camera_height)) {
    return invalidArgument("image size " + std::to_string(width) + "x" + std::to_string(height) +
                           " exceeds the maximum " + std::to_string(scene.max_camera_width) + "x" +
                           std::to_string(scene.max_camera_height) + "; 0 means the default");
  }
  out->width = width ? static_cast<int>(width) : scene.camera.width;
  out->height = height ? static_cast<int>(height) : scene.camera.height;
  const double aspect =
      static_cast<double>(std::max(out->width, out->height)) / std::min(out->width, out->height);
  if (aspect > kMaxAspect) {
    return invalidArgument("image size " + std::to_string(out->width) + "x" +
                           std::to_string(out->height) + " has an aspect ratio above " +
                           num(kMaxAspect) + ":1; choose a less elongated image");
  }
  return grpc::Status::OK;
}

grpc::Status checkPose(const v1::CameraRequest& in, CameraParams* out) {
  for (auto [v, name] :
       {std::pair{&in.eye(), "eye"}, {&in.look_at(), "look_at"}, {&in.up(), "up"}}) {
    if (auto st = checkVec3(*v, {"", name}); !st.ok()) return st;
  }
  if (!in.custom_pose()) return grpc::Status::OK;
  out->eye = fromProto(in.eye());
  out->look_at = fromProto(in.look_at());
  out->up = fromProto(in.up());
  try {
    worldFromCamera(*out);
  } catch (const std::invalid_argument& e) {
    return invalidArgument(std::string("custom camera pose: ") + e.what() +
                           "; give distinct eye and look_at and an up not along the view");
  }
  return grpc::Status::OK;
}

grpc::Status checkCamera(const v1::CameraRequest& in, const sim::SceneConfig& scene,
                         CameraParams* out) {
  *out = scene.camera;
  if (auto st = checkImageSize(in.width(), in.height(), scene, out); !st.ok()) return st;
  if (auto st = checkFinite(in.fov_y_rad(), {"", "fov_y_rad"}); !st.ok()) return st;
  if (in.fov_y_rad() != 0.0) {
    if (in.fov_y_rad() < kMinFov || in.fov_y_rad() > kMaxFov) {
      return invalidArgument("fov_y_rad is " + num(in.fov_y_rad()) + "; use 0 (default " +
                             num(scene.camera.fov_y) + ") or a value in [" + num(kMinFov) + ", " +
                             num(kMaxFov) + "] rad");
    }
    out->fov_y = in.fov_y_rad();
  }
  if (auto st = checkPose(in, out); !st.ok()) return st;
  if (in.encoding() != v1::IMAGE_ENCODING_RAW_RGB8 && in.encoding() != v1::IMAGE_ENCODING_PNG) {
    return invalidArgument("encoding has the unknown value " + std::to_string(in.encoding()) +
                           "; use IMAGE_ENCODING_RAW_RGB8 (0) or IMAGE_ENCODING_PNG (1)");
  }
  return grpc::Status::OK;
}

}  // namespace

grpc::Status invalidArgument(const std::string& message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, message};
}

grpc::Status validateSessionId(const std::string& id, std::string_view field) {
  if (id.empty()) {
    return invalidArgument(join(field, "session_id") +
                           " is empty; pass the id that CreateSession returned");
  }
  // Ids are 32 hex characters. A longer one is no id, and is not echoed back: a 4 MB
  // request could otherwise make a 4 MB status message, past what a client accepts.
  if (id.size() > kMaxSessionIdBytes) {
    return invalidArgument(join(field, "session_id") + " has " + std::to_string(id.size()) +
                           " bytes; the ids CreateSession returns have 32 characters");
  }
  return grpc::Status::OK;
}

grpc::Status validateSessionOptions(const v1::SessionOptions& in, const sim::SceneConfig& scene,
                                    sim::SessionOptions* out) {
  if (auto st = checkRate(in.physics_rate_hz(), scene.physics); !st.ok()) return st;
  if (auto st = checkTimeout(in.timeout_s(), scene.physics); !st.ok()) return st;
  sim::TargetMode mode{};
  if (auto st =
          parseTargetMode(in.default_target_mode(), {"", "options.default_target_mode"}, &mode);
      !st.ok()) {
    return st;
  }
  if (mode == sim::TargetMode::kExplicit) {
    return invalidArgument(
        "options.default_target_mode cannot be TARGET_MODE_EXPLICIT; an explicit target is "
        "given per Reset");
  }
  sim::AppearanceOptions appearance;
  if (auto st = appearanceFromProto(in.appearance(), "options.appearance", &appearance); !st.ok())
    return st;
  out->appearance = appearance;
  out->physics_rate_hz = in.physics_rate_hz();
  out->timeout_s = in.timeout_s();
  out->physical_cylinder = in.physical_cylinder();
  out->default_target_mode =
      mode == sim::TargetMode::kDefault ? sim::TargetMode::kWholeTable : mode;
  return grpc::Status::OK;
}

grpc::Status validateReset(const v1::ResetRequest& in, const sim::SceneConfig& scene,
                           std::string_view field, sim::ResetSpec* out) {
  const Name target_name{field, "target"};
  if (auto st = checkVec3(in.target(), target_name); !st.ok()) return st;
  sim::TargetMode mode{};
  if (auto st = parseTargetMode(in.target_mode(), {field, "target_mode"}, &mode); !st.ok()) {
    return st;
  }
  if (auto st = parsePlacement(in.placement(), {field, "placement"}, &out->placement); !st.ok()) {
    return st;
  }
  out->mode = mode;
  out->target.reset();
  out->seed.reset();
  if (in.has_seed()) out->seed = in.seed();
  if (mode == sim::TargetMode::kExplicit) {
    if (!in.has_target()) {
      return invalidArgument(target_name.str() +
                             " is missing; TARGET_MODE_EXPLICIT needs a target");
    }
    if (auto st = checkOnTable(in.target(), scene, target_name); !st.ok()) return st;
    out->target = fromProto(in.target());
  }
  return grpc::Status::OK;
}

grpc::Status validateExecute(const v1::ExecuteRequest& in, const sim::RobotModel& model,
                             std::string_view field, sim::TargetKind* kind) {
  const auto& targets = in.joint_targets();
  const Name name{field, "joint_targets"};
  if (targets.size() != model.dof()) {
    std::string joints;
    if (model.dof() > 0)
      joints = " (" + model.joints.front().name + ".." + model.joints.back().name + ")";
    return invalidArgument(name.str() + " has " + std::to_string(targets.size()) +
                           " values; the robot has " + std::to_string(model.dof()) + " joints" +
                           joints);
  }
  for (int i = 0; i < targets.size(); ++i) {
    if (!std::isfinite(targets[i])) {
      return invalidArgument(name.str() + "[" + std::to_string(i) + "] (" + model.joints[i].name +
                             ") is " + num(targets[i]) + "; every target must be finite");
    }
  }
  switch (in.kind()) {
    case v1::TARGET_KIND_ABSOLUTE:
      *kind = sim::TargetKind::kAbsolute;
      return grpc::Status::OK;
    case v1::TARGET_KIND_DELTA:
      *kind = sim::TargetKind::kDelta;
      return grpc::Status::OK;
    default:
      return invalidArgument(join(field, "kind") + " has the unknown value " +
                             std::to_string(in.kind()) +
                             "; use TARGET_KIND_ABSOLUTE (0) or TARGET_KIND_DELTA (1)");
  }
}

grpc::Status validateCamera(const v1::CameraRequest& in, const sim::SceneConfig& scene,
                            std::string_view field, CameraParams* out) {
  grpc::Status st = checkCamera(in, scene, out);
  if (st.ok() || field.empty()) return st;
  return invalidArgument(std::string(field) + ": " + st.error_message());
}

}  // namespace reach::service
