#pragma once
// Appearance options and draws between reach.v1 and reach::sim. The ranges are matched by
// name through protobuf reflection, following sim::rangeFields(): a new range is one row
// there and one field in the proto.
#include <grpcpp/support/status.h>

#include <cstdint>
#include <string_view>

#include "reach/sim/appearance.h"
#include "reach/v1/reach.pb.h"

namespace reach::service {

// The preset's ranges with the set overrides applied, validated; INVALID_ARGUMENT naming
// the field (prefixed with `field`) and what to fix.
grpc::Status appearanceFromProto(const v1::AppearanceOptions& in, std::string_view field,
                                 sim::AppearanceOptions* out);
// Every range in force, so a client sees what its session draws from.
void toProto(const sim::AppearanceOptions& in, v1::AppearanceOptions* out);
// One frame's draw; without the camera's perturbation when hide_camera.
void toProto(const sim::Appearance& in, bool hide_camera, std::uint64_t noise_seed,
             v1::AppearanceDraw* out);

}  // namespace reach::service
