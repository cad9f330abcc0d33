#include "reach/sim/appearance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include "reach/sim/sim_error.h"

namespace reach::sim {
namespace {

using R = AppearanceRanges;

constexpr RangeField kFields[] = {
    {"light_tilt_deg", &R::light_tilt_deg, 0, 60, false},
    {"light_intensity", &R::light_intensity, 0.2, 3, false},
    {"light_red", &R::light_red, 0.5, 1.5, false},
    {"light_green", &R::light_green, 0.5, 1.5, false},
    {"light_blue", &R::light_blue, 0.5, 1.5, false},
    {"ambient", &R::ambient, 0, 1, false},
    {"specular", &R::specular, 0, 1, false},
    {"table_hue_deg", &R::table_hue_deg, -180, 180, false},
    {"table_saturation", &R::table_saturation, 0, 2, false},
    {"table_value", &R::table_value, 0.2, 2, false},
    {"table_grain", &R::table_grain, 0, 0.9, false},
    {"table_stains", &R::table_stains, 0, 0.9, false},
    // Within +-30 degrees of the scene's blue, the target stays "blue" to a person.
    {"cylinder_hue_deg", &R::cylinder_hue_deg, -30, 30, false},
    {"cylinder_saturation", &R::cylinder_saturation, 0.5, 1, false},
    {"cylinder_value", &R::cylinder_value, 0.4, 1.2, false},
    {"arm_value", &R::arm_value, 0.3, 1.5, false},
    {"clutter_count", &R::clutter_count, 0, 8, true},
    {"clutter_size_m", &R::clutter_size_m, 0.01, 0.12, false},
    {"camera_shift_m", &R::camera_shift_m, -0.1, 0.1, false},
    {"camera_tilt_deg", &R::camera_tilt_deg, -10, 10, false},
    {"camera_focal_scale", &R::camera_focal_scale, 0.8, 1.2, false},
    {"blur_sigma_px", &R::blur_sigma_px, 0, 5, false},
    {"noise_sigma", &R::noise_sigma, 0, 64, false},
    {"shot_noise", &R::shot_noise, 0, 4, false},
    {"jpeg_quality", &R::jpeg_quality, 0, 100, true},
};

constexpr int kMaxClutter = 8;
constexpr int kPlacementTries = 200;
constexpr double kClutterGap = 0.01;  // m between two objects' footprints

[[noreturn]] void invalid(const std::string& what) {
  throw SimError(SimError::Code::kInvalidArgument, what);
}

double draw(const Range& r, Rng& rng) { return r.lo + (r.hi - r.lo) * rng.uniform(); }

// The scene's light direction turned by tilt towards azimuth (radians about it).
Eigen::Vector3f tiltedLight(const Eigen::Vector3f& base, double tilt_deg, double azimuth) {
  if (tilt_deg == 0.0) return base;
  const Eigen::Vector3d d = base.cast<double>().normalized();
  const Eigen::Vector3d e1 = d.unitOrthogonal();
  const Eigen::Vector3d e2 = d.cross(e1);
  const Eigen::Vector3d axis = std::cos(azimuth) * e1 + std::sin(azimuth) * e2;
  return (Eigen::AngleAxisd(tilt_deg * std::numbers::pi / 180.0, axis) * d).cast<float>();
}

// A clutter object's shape from fixed draws: kind, size, two aspects and its colour, whose
// hue keeps blue below red or green (0..160 or 320..360 degrees), so that the target stays
// the only blue thing.
ClutterObject drawClutterShape(const AppearanceRanges& r, Rng& rng) {
  const double kind = rng.uniform(), size = draw(r.clutter_size_m, rng);
  const double a1 = rng.uniform(0.5, 1.0), a2 = rng.uniform(0.4, 1.0);
  double hue = rng.uniform(0.0, 200.0);
  if (hue > 160.0) hue += 160.0;
  const double sat = rng.uniform(0.3, 0.9), val = rng.uniform(0.35, 0.9);
  ClutterObject o;
  o.shape.rgba = shiftHsv({1.0f, 0.0f, 0.0f, 1.0f}, hue, sat, val);
  if (kind < 1.0 / 3.0) {
    o.shape.type = Shape::Type::kBox;
    o.shape.size = {size, size * a1, size * a2};
    o.footprint_radius = 0.5 * std::hypot(size, size * a1);
  } else if (kind < 2.0 / 3.0) {
    o.shape.type = Shape::Type::kCylinder;
    o.shape.size = {0.5 * size * a1, size * (0.6 + 0.8 * a2), 0.0};
    o.footprint_radius = o.shape.size.x();
  } else {
    o.shape.type = Shape::Type::kSphere;
    o.shape.size = {0.5 * size, 0.0, 0.0};
    o.footprint_radius = o.shape.size.x();
  }
  return o;
}

double restingHalfHeight(const Shape& s) {
  switch (s.type) {
    case Shape::Type::kBox:
      return 0.5 * s.size.z();
    case Shape::Type::kCylinder:
      return 0.5 * s.size.y();
    default:
      return s.size.x();
  }
}

bool clear(const Eigen::Vector2d& p, double radius, const Eigen::Vector2d& other,
           double other_radius) {
  return (p - other).norm() >= radius + other_radius;
}

}  // namespace

std::span<const RangeField> rangeFields() { return kFields; }

AppearanceRanges presetRanges(AppearancePreset preset) {
  AppearanceRanges r;
  if (preset == AppearancePreset::kNone) return r;
  const bool strong = preset == AppearancePreset::kStrong;
  const auto pm = [](double a) { return Range{-a, a}; };
  const auto around1 = [](double a) { return Range{1 - a, 1 + a}; };
  r.light_tilt_deg = {0, strong ? 35.0 : 15.0};
  r.light_intensity = around1(strong ? 0.3 : 0.15);
  r.light_red = r.light_green = r.light_blue = around1(strong ? 0.15 : 0.05);
  r.ambient = strong ? Range{0.25, 0.45} : Range{0.30, 0.40};
  r.specular = {0, strong ? 0.3 : 0.1};
  r.shadows = strong;
  r.table_hue_deg = pm(strong ? 20 : 10);
  r.table_saturation = around1(strong ? 0.3 : 0.15);
  r.table_value = around1(strong ? 0.3 : 0.15);
  r.table_grain = {0, strong ? 0.15 : 0.06};
  r.table_stains = {0, strong ? 0.3 : 0.1};
  r.cylinder_hue_deg = pm(strong ? 15 : 8);
  r.cylinder_saturation = {strong ? 0.7 : 0.85, 1.0};
  r.cylinder_value = {strong ? 0.65 : 0.85, 1.0};
  r.arm_value = around1(strong ? 0.25 : 0.1);
  r.clutter_count = strong ? Range{2, 5} : Range{0, 0};
  r.clutter_size_m = {0.03, 0.07};
  r.camera_shift_m = pm(strong ? 0.02 : 0.005);
  r.camera_tilt_deg = pm(strong ? 2.0 : 0.5);
  r.camera_focal_scale = around1(strong ? 0.03 : 0.01);
  r.blur_sigma_px = strong ? Range{0.3, 1.0} : Range{0, 0.5};
  r.noise_sigma = strong ? Range{1, 5} : Range{0, 2};
  r.shot_noise = {0, strong ? 0.05 : 0.02};
  r.jpeg_quality = strong ? Range{70, 95} : Range{0, 0};
  return r;
}

std::optional<AppearancePreset> presetNamed(const std::string& name) {
  for (auto p : {AppearancePreset::kNone, AppearancePreset::kMild, AppearancePreset::kStrong})
    if (name == presetName(p)) return p;
  return std::nullopt;
}

const char* presetName(AppearancePreset preset) {
  switch (preset) {
    case AppearancePreset::kMild:
      return "mild";
    case AppearancePreset::kStrong:
      return "strong";
    default:
      return "none";
  }
}

void validateRanges(const AppearanceRanges& ranges) {
  for (const RangeField& f : kFields) {
    const Range& r = ranges.*f.member;
    // Streams rather than string sums: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
    std::ostringstream name, given;
    name << "appearance." << f.name;
    given << '[' << r.lo << ", " << r.hi << ']';
    std::ostringstream why;
    if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) {
      why << name.str() << " must be finite, got " << given.str();
    } else if (r.lo > r.hi) {
      why << name.str() << ": min " << r.lo << " is above max " << r.hi << "; give min <= max";
    } else if (r.lo < f.min || r.hi > f.max) {
      why << name.str() << ' ' << given.str() << " must lie within [" << f.min << ", " << f.max
          << ']';
    } else if (f.integer && (r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi))) {
      why << name.str() << " takes whole numbers, got " << given.str();
    }
    if (!why.str().empty()) invalid(why.str());
  }
}

Appearance neutralAppearance(const SceneConfig& scene) {
  Appearance a;
  a.table_rgba = scene.table.rgba;
  a.cylinder_rgba = scene.cylinder.rgba;
  return a;
}

Appearance drawAppearance(const AppearanceRanges& r, const SceneConfig& scene, Rng& rng) {
  Appearance a = neutralAppearance(scene);
  Lighting& l = a.lighting;
  const double tilt = draw(r.light_tilt_deg, rng);
  const double azimuth = rng.uniform(0.0, 2.0 * std::numbers::pi);
  l.direction = tiltedLight(l.direction, tilt, azimuth);
  l.intensity = static_cast<float>(draw(r.light_intensity, rng));
  const double red = draw(r.light_red, rng), green = draw(r.light_green, rng);
  l.colour = Eigen::Vector3d(red, green, draw(r.light_blue, rng)).cast<float>();
  l.ambient = static_cast<float>(draw(r.ambient, rng));
  l.specular = static_cast<float>(draw(r.specular, rng));
  l.shadows = r.shadows;

  const double th = draw(r.table_hue_deg, rng), ts = draw(r.table_saturation, rng);
  a.table_rgba = shiftHsv(scene.table.rgba, th, ts, draw(r.table_value, rng));
  a.table_texture.grain = static_cast<float>(draw(r.table_grain, rng));
  a.table_texture.stains = static_cast<float>(draw(r.table_stains, rng));
  a.table_texture.seed = static_cast<std::uint32_t>(rng.next() >> 32);
  const double ch = draw(r.cylinder_hue_deg, rng), cs = draw(r.cylinder_saturation, rng);
  a.cylinder_rgba = shiftHsv(scene.cylinder.rgba, ch, cs, draw(r.cylinder_value, rng));
  a.arm_value = static_cast<float>(draw(r.arm_value, rng));

  const int count = static_cast<int>(std::lround(draw(r.clutter_count, rng)));
  for (int i = 0; i < kMaxClutter; ++i) {
    ClutterObject o = drawClutterShape(r, rng);
    if (i < count) a.clutter.push_back(o);
  }

  CameraPerturbation& c = a.camera;
  for (int i = 0; i < 3; ++i) c.shift_m[i] = draw(r.camera_shift_m, rng);
  for (int i = 0; i < 3; ++i) c.tilt_deg[i] = draw(r.camera_tilt_deg, rng);
  c.focal_scale = draw(r.camera_focal_scale, rng);

  a.sensor.blur_sigma_px = static_cast<float>(draw(r.blur_sigma_px, rng));
  a.sensor.noise_sigma = static_cast<float>(draw(r.noise_sigma, rng));
  a.sensor.shot_noise = static_cast<float>(draw(r.shot_noise, rng));
  a.sensor.jpeg_quality = static_cast<int>(std::lround(draw(r.jpeg_quality, rng)));
  return a;
}

void placeClutter(Appearance& a, const SceneConfig& scene, const Eigen::Vector2d& target_xy,
                  double target_clearance, Rng& rng) {
  const TargetArea area = targetArea(scene);
  const SpawnConfig& spawn = scene.spawn;
  std::vector<ClutterObject> placed;
  placed.reserve(a.clutter.size());
  for (ClutterObject& o : a.clutter) {
    const double r = o.footprint_radius;
    // Every object takes the same number of draws, placed or not, so one that finds no
    // place does not move the others.
    std::optional<Eigen::Vector2d> where;
    double yaw = 0.0;
    for (int t = 0; t < kPlacementTries; ++t) {
      const Eigen::Vector2d p(rng.uniform(area.x_min + r, area.x_max - r),
                              rng.uniform(area.y_min + r, area.y_max - r));
      const double turn = rng.uniform(-std::numbers::pi, std::numbers::pi);
      if (where) continue;
      bool ok = clear(p, r, spawn.base_centre, spawn.base_radius) &&
                clear(p, r, target_xy, target_clearance);
      for (const ClutterObject& q : placed)
        ok = ok && clear(p, r + kClutterGap, q.pose.translation().head<2>(), q.footprint_radius);
      if (ok) {
        where = p;
        yaw = turn;
      }
    }
    if (!where) continue;
    o.pose = Eigen::Isometry3d::Identity();
    o.pose.translation() << where->x(), where->y(),
        scene.table.surfaceZ() + restingHalfHeight(o.shape);
    o.pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    placed.push_back(o);
  }
  a.clutter = std::move(placed);
}

CameraParams perturbCamera(const CameraParams& nominal, const CameraPerturbation& p) {
  if (p.identity()) return nominal;
  const Eigen::Isometry3d world_from_cam = worldFromCamera(nominal);
  const double deg = std::numbers::pi / 180.0;
  const Eigen::Matrix3d turn = (Eigen::AngleAxisd(p.tilt_deg.x() * deg, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(p.tilt_deg.y() * deg, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(p.tilt_deg.z() * deg, Eigen::Vector3d::UnitZ()))
                                   .toRotationMatrix();
  const Eigen::Matrix3d rot = world_from_cam.linear() * turn;
  CameraParams out = nominal;
  out.eye = nominal.eye + p.shift_m;
  out.look_at = out.eye + (nominal.look_at - nominal.eye).norm() * rot.col(2);
  out.up = -rot.col(1);  // camera Y points down the image
  out.fov_y = 2.0 * std::atan(std::tan(0.5 * nominal.fov_y) / p.focal_scale);
  return out;
}

Eigen::Vector4f shiftHsv(const Eigen::Vector4f& rgba, double hue_deg, double saturation,
                         double value) {
  if (hue_deg == 0.0 && saturation == 1.0 && value == 1.0) return rgba;
  const double r = rgba[0], g = rgba[1], b = rgba[2];
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b});
  const double delta = mx - mn;
  double h = 0.0;
  if (delta > 0.0) {
    if (mx == r) {
      h = 60.0 * std::fmod((g - b) / delta + 6.0, 6.0);
    } else if (mx == g) {
      h = 60.0 * ((b - r) / delta + 2.0);
    } else {
      h = 60.0 * ((r - g) / delta + 4.0);
    }
  }
  const double s = std::clamp((mx > 0.0 ? delta / mx : 0.0) * saturation, 0.0, 1.0);
  const double v = std::clamp(mx * value, 0.0, 1.0);
  h = std::fmod(h + hue_deg + 360.0, 360.0);
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(h / 60.0, 2.0) - 1.0)), m = v - c;
  std::array<double, 3> out{};
  switch (static_cast<int>(h / 60.0) % 6) {
    case 0:
      out = {c, x, 0};
      break;
    case 1:
      out = {x, c, 0};
      break;
    case 2:
      out = {0, c, x};
      break;
    case 3:
      out = {0, x, c};
      break;
    case 4:
      out = {x, 0, c};
      break;
    default:
      out = {c, 0, x};
      break;
  }
  return {static_cast<float>(out[0] + m), static_cast<float>(out[1] + m),
          static_cast<float>(out[2] + m), rgba[3]};
}

}  // namespace reach::sim
