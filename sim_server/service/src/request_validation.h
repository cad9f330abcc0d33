#pragma once
// Checks every field of a request before anything changes, and converts it to the
// simulation's types. Each failure is INVALID_ARGUMENT with a message that names the field
// and says what to fix; `field` prefixes the names (e.g. "items[2].execute_request").
#include <grpcpp/support/status.h>

#include <string>
#include <string_view>

#include "reach/common/camera.h"
#include "reach/sim/robot_model.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/sim_world.h"
#include "reach/v1/reach.pb.h"

namespace reach::service {

grpc::Status invalidArgument(const std::string& message);

grpc::Status validateSessionId(const std::string& id, std::string_view field);
grpc::Status validateSessionOptions(const v1::SessionOptions& in, const sim::SceneConfig& scene,
                                    sim::SessionOptions* out);
grpc::Status validateReset(const v1::ResetRequest& in, const sim::SceneConfig& scene,
                           std::string_view field, sim::ResetSpec* out);
// Checks the targets; the caller passes in.joint_targets() on to the world.
grpc::Status validateExecute(const v1::ExecuteRequest& in, const sim::RobotModel& model,
                             std::string_view field, sim::TargetKind* kind);
// field names the request inside a batch ("items[3].camera"); empty for Camera itself.
grpc::Status validateCamera(const v1::CameraRequest& in, const sim::SceneConfig& scene,
                            std::string_view field, CameraParams* out);

}  // namespace reach::service
