#pragma once
// Appearance and camera randomisation: what a session's frames look like (light, surfaces,
// clutter on the table, where the camera really is, the sensor's noise), drawn from the
// session's seed within ranges that a named preset fills and each field may override.
// Preset `none` with no override draws nothing and leaves every frame as it always was.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "reach/common/camera.h"
#include "reach/common/rng.h"
#include "reach/sim/geometry.h"
#include "reach/sim/scene_config.h"
#include "reach/sim/view_conditions.h"

namespace reach::sim {

// A closed interval a value is drawn from uniformly; lo == hi fixes it.
struct Range {
  double lo = 0.0, hi = 0.0;
  bool operator==(const Range&) const = default;
};

// Every randomised quantity, by what it does to the frame. Hue, saturation and value of the
// table and cylinder and the arm's value act on the scene's own colours (offset in degrees,
// scale), so the identities (0, 1, 1) keep them.
struct AppearanceRanges {
  Range light_tilt_deg{0, 0};  // the light's direction turned from the scene's, any azimuth
  Range light_intensity{1, 1};
  Range light_red{1, 1}, light_green{1, 1}, light_blue{1, 1};  // the light's colour gains
  Range ambient{0.35, 0.35};
  Range specular{0, 0};
  bool shadows = false;
  Range table_hue_deg{0, 0}, table_saturation{1, 1}, table_value{1, 1};
  Range table_grain{0, 0}, table_stains{0, 0};
  Range cylinder_hue_deg{0, 0}, cylinder_saturation{1, 1}, cylinder_value{1, 1};
  Range arm_value{1, 1};
  Range clutter_count{0, 0};         // integer objects on the table
  Range clutter_size_m{0.03, 0.06};  // their largest extent
  Range camera_shift_m{0, 0};        // per axis of the world
  Range camera_tilt_deg{0, 0};       // per axis of the camera
  Range camera_focal_scale{1, 1};    // focal length (both axes) times this
  Range blur_sigma_px{0, 0};
  Range noise_sigma{0, 0};   // 8-bit levels
  Range shot_noise{0, 0};    // variance per level
  Range jpeg_quality{0, 0};  // integer; 0: no JPEG
  bool operator==(const AppearanceRanges&) const = default;
};

enum class AppearancePreset { kNone, kMild, kStrong };
AppearanceRanges presetRanges(AppearancePreset preset);
// "none", "mild", "strong"; nullopt for another name.
std::optional<AppearancePreset> presetNamed(const std::string& name);
const char* presetName(AppearancePreset preset);

// One Range field of AppearanceRanges: its name (as in the proto and the docs), the bounds
// any value of it must keep, and whether it takes integers only. The one table that
// validation, the proto translation and the docs follow.
struct RangeField {
  const char* name;
  Range AppearanceRanges::*member;
  double min, max;
  bool integer;
};
std::span<const RangeField> rangeFields();

// Throws SimError(kInvalidArgument) naming the field and what to fix (non-finite, lo > hi,
// outside its bounds, not an integer).
void validateRanges(const AppearanceRanges& ranges);

struct AppearanceOptions {
  AppearancePreset preset = AppearancePreset::kNone;
  AppearanceRanges ranges;  // the preset's, with the caller's overrides applied
  // false: one draw per session (clutter is placed anew at every reset, away from the
  // target); true: everything is drawn anew at every reset.
  bool redraw_per_reset = false;
  // The frame reports the nominal camera instead of the perturbed one (a miscalibration).
  bool hide_camera_perturbation = false;
  bool enabled() const { return !(ranges == AppearanceRanges{}); }
};

// How the camera actually stands against its nominal pose: a shift of the eye (world), a
// turn about the camera's own axes (OpenCV X right, Y down, Z forward), a focal scale.
// Applied to the default top view only; a custom pose is a virtual camera and stays exact.
struct CameraPerturbation {
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tilt_deg = Eigen::Vector3d::Zero();
  double focal_scale = 1.0;
  bool identity() const {
    return shift_m.isZero(0.0) && tilt_deg.isZero(0.0) && focal_scale == 1.0;
  }
};

// An object on the table that is not the target: drawn, and a static body the arm meets.
struct ClutterObject {
  Shape shape;  // shape.origin unused
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double footprint_radius = 0.0;  // of the circle on the table that holds it
};

// One draw: everything the session's frames look like. Default-constructed (with the
// scene's colours) it is the look of every frame before randomisation existed.
struct Appearance {
  Lighting lighting;
  SensorParams sensor;
  Eigen::Vector4f table_rgba{0.55f, 0.40f, 0.25f, 1.0f};
  SurfaceTexture table_texture;
  Eigen::Vector4f cylinder_rgba{0.0f, 0.0f, 1.0f, 1.0f};
  float arm_value = 1.0f;
  std::vector<ClutterObject> clutter;  // placed at every reset
  CameraPerturbation camera;
};

// The scene's own look (no draw).
Appearance neutralAppearance(const SceneConfig& scene);
// Draws everything but the clutter's placement. Consumes a fixed number of draws per field
// (so a range changed from fixed to spread does not shift the others).
Appearance drawAppearance(const AppearanceRanges& ranges, const SceneConfig& scene, Rng& rng);
// Places appearance.clutter on the table top: inside the target area, clear of the arm's
// base, of the target's footprint (radius target_clearance around target_xy) and of each
// other. An object that finds no place after many tries is left out.
void placeClutter(Appearance& appearance, const SceneConfig& scene,
                  const Eigen::Vector2d& target_xy, double target_clearance, Rng& rng);
// The camera as it really stands.
CameraParams perturbCamera(const CameraParams& nominal, const CameraPerturbation& p);
// rgb in [0, 1] turned by hue_deg, saturation and value scaled, alpha kept. The identity
// (0, 1, 1) returns rgba unchanged, bit for bit.
Eigen::Vector4f shiftHsv(const Eigen::Vector4f& rgba, double hue_deg, double saturation,
                         double value);

}  // namespace reach::sim
