#include "appearance_convert.h"

#include <string>

#include "proto_convert.h"
#include "reach/sim/sim_error.h"

namespace reach::service {
namespace {

using google::protobuf::FieldDescriptor;

const FieldDescriptor* rangeField(const sim::RangeField& f) {
  return v1::AppearanceRanges::descriptor()->FindFieldByName(f.name);
}

const char* shapeName(sim::Shape::Type t) {
  switch (t) {
    case sim::Shape::Type::kBox:
      return "box";
    case sim::Shape::Type::kCylinder:
      return "cylinder";
    case sim::Shape::Type::kSphere:
      return "sphere";
    default:
      return "capsule";
  }
}

template <typename V>
void assignRgb(const V& rgb, google::protobuf::RepeatedField<float>* out) {
  for (int i = 0; i < 3; ++i) out->Add(static_cast<float>(rgb[i]));
}

}  // namespace

grpc::Status appearanceFromProto(const v1::AppearanceOptions& in, std::string_view field,
                                 sim::AppearanceOptions* out) {
  const std::string prefix = std::string(field) + ".";
  if (!v1::AppearancePreset_IsValid(in.preset())) {
    return {grpc::StatusCode::INVALID_ARGUMENT,
            prefix + "preset " + std::to_string(in.preset()) +
                " is not an AppearancePreset; use APPEARANCE_PRESET_NONE, _MILD or _STRONG"};
  }
  sim::AppearanceOptions o;
  o.preset = static_cast<sim::AppearancePreset>(in.preset());
  o.ranges = sim::presetRanges(o.preset);
  const v1::AppearanceRanges& over = in.overrides();
  const auto* reflection = over.GetReflection();
  for (const sim::RangeField& f : sim::rangeFields()) {
    const FieldDescriptor* d = rangeField(f);
    if (d == nullptr || !reflection->HasField(over, d)) continue;
    const auto& r = static_cast<const v1::Range&>(reflection->GetMessage(over, d));
    o.ranges.*f.member = {r.min(), r.max()};
  }
  if (over.has_shadows()) o.ranges.shadows = over.shadows();
  o.redraw_per_reset = in.redraw_per_reset();
  o.hide_camera_perturbation = in.hide_camera_perturbation();
  try {
    sim::validateRanges(o.ranges);
  } catch (const sim::SimError& e) {
    // The core names fields "appearance.<range>"; the request calls them overrides.
    std::string what = e.what();
    if (what.rfind("appearance.", 0) == 0) what = prefix + "overrides." + what.substr(11);
    return {grpc::StatusCode::INVALID_ARGUMENT,
            what + " (preset " + sim::presetName(o.preset) + "'s ranges with your overrides)"};
  }
  *out = o;
  return grpc::Status::OK;
}

void toProto(const sim::AppearanceOptions& in, v1::AppearanceOptions* out) {
  out->set_preset(static_cast<v1::AppearancePreset>(in.preset));
  out->set_redraw_per_reset(in.redraw_per_reset);
  out->set_hide_camera_perturbation(in.hide_camera_perturbation);
  v1::AppearanceRanges* ranges = out->mutable_overrides();
  const auto* reflection = ranges->GetReflection();
  for (const sim::RangeField& f : sim::rangeFields()) {
    const FieldDescriptor* d = rangeField(f);
    if (d == nullptr) continue;
    auto* r = static_cast<v1::Range*>(reflection->MutableMessage(ranges, d));
    r->set_min((in.ranges.*f.member).lo);
    r->set_max((in.ranges.*f.member).hi);
  }
  ranges->set_shadows(in.ranges.shadows);
}

void toProto(const sim::Appearance& in, bool hide_camera, std::uint64_t noise_seed,
             v1::AppearanceDraw* out) {
  const sim::Lighting& l = in.lighting;
  toProto(Eigen::Vector3d(l.direction.cast<double>().normalized()), out->mutable_light_direction());
  assignRgb(l.colour, out->mutable_light_colour());
  out->set_light_intensity(l.intensity);
  out->set_ambient(l.ambient);
  out->set_specular(l.specular);
  out->set_shadows(l.shadows);
  assignRgb(in.table_rgba, out->mutable_table_rgb());
  out->set_table_grain(in.table_texture.grain);
  out->set_table_stains(in.table_texture.stains);
  assignRgb(in.cylinder_rgba, out->mutable_cylinder_rgb());
  out->set_arm_value(in.arm_value);
  for (const sim::ClutterObject& c : in.clutter) {
    v1::ClutterObject* o = out->add_clutter();
    o->set_shape(shapeName(c.shape.type));
    toProto(c.shape.size, o->mutable_size());
    toProto(Eigen::Vector3d(c.pose.translation()), o->mutable_position());
    const Eigen::Matrix3d r = c.pose.linear();
    o->set_yaw(std::atan2(r(1, 0), r(0, 0)));
    assignRgb(c.shape.rgba, o->mutable_rgb());
  }
  if (!hide_camera) {
    toProto(in.camera.shift_m, out->mutable_camera_shift_m());
    toProto(in.camera.tilt_deg, out->mutable_camera_tilt_deg());
    out->set_camera_focal_scale(in.camera.focal_scale);
  }
  out->set_blur_sigma_px(in.sensor.blur_sigma_px);
  out->set_noise_sigma(in.sensor.noise_sigma);
  out->set_shot_noise(in.sensor.shot_noise);
  out->set_jpeg_quality(static_cast<unsigned>(in.sensor.jpeg_quality));
  out->set_noise_seed(noise_seed);
}

}  // namespace reach::service
