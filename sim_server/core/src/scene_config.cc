#include "reach/sim/scene_config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string_view>

#include "reach/common/file_checks.h"

namespace reach::sim {
namespace {

// Bounds of physics.limits: 10^5 Hz over 3600 s is 3.6e8 steps, well within an int.
constexpr double kMinRateHz = 1.0, kMaxRateHz = 1e5, kMaxTimeoutS = 3600.0;

// Reads one YAML file; every error names the file and the dotted key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + key + ": " + what);
  }

  // Rejects keys outside `allowed` so a typo does not silently keep a default.
  void onlyKeys(const YAML::Node& map, const std::string& key,
                std::initializer_list<std::string_view> allowed) const {
    if (!map) return;
    if (!map.IsMap()) fail(key.empty() ? "<root>" : key, "must be a mapping");
    for (const auto& kv : map) {
      const auto name = kv.first.as<std::string>();
      bool ok = false;
      for (auto a : allowed) ok = ok || a == name;
      if (!ok) fail(join(key, name), "unknown key");
    }
  }

  double number(const YAML::Node& n, const std::string& key, double fallback) const {
    if (!n) return fallback;
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "must be finite");
      return v;
    } catch (const YAML::Exception&) {
      fail(key, "must be a number");
    }
  }
  double positive(const YAML::Node& n, const std::string& key, double fallback) const {
    const double v = number(n, key, fallback);
    if (!(v > 0.0)) fail(key, "must be > 0");
    return v;
  }
  int integer(const YAML::Node& n, const std::string& key, int fallback, int lo, int hi) const {
    if (!n) return fallback;
    int v = 0;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "must be an integer");
    }
    if (v < lo || v > hi)
      fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  bool boolean(const YAML::Node& n, const std::string& key, bool fallback) const {
    if (!n) return fallback;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "must be true or false");
    }
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n) fail(key, "is required");
    try {
      const auto s = n.as<std::string>();
      if (s.empty()) fail(key, "must not be empty");
      return s;
    } catch (const YAML::Exception&) {
      fail(key, "must be a string");
    }
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& key,
                                  const Eigen::Matrix<double, N, 1>& fallback) const {
    if (!n) return fallback;
    if (!n.IsSequence() || static_cast<int>(n.size()) != N)
      fail(key, "must be a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(n[i], key + "[" + std::to_string(i) + "]", 0.0);
    return v;
  }
  Eigen::Vector4f rgba(const YAML::Node& n, const std::string& key,
                       const Eigen::Vector4f& fallback) const {
    const Eigen::Vector4d v = vec<4>(n, key, fallback.cast<double>());
    if ((v.array() < 0.0).any() || (v.array() > 1.0).any())
      fail(key, "components must be in [0, 1]");
    return v.cast<float>();
  }
  // [lo, hi] with lo < hi.
  Eigen::Vector2d range(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    const Eigen::Vector2d r = vec<2>(n, key, Eigen::Vector2d(lo, hi));
    if (!(r[0] < r[1])) fail(key, "must be [min, max] with min < max");
    return r;
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

 private:
  std::string file_;
};

Eigen::Isometry3d poseFrom(const Reader& r, const YAML::Node& n, const std::string& key) {
  r.onlyKeys(n, key, {"xyz", "rpy"});
  const Eigen::Vector3d xyz = r.vec<3>(n["xyz"], key + ".xyz", Eigen::Vector3d::Zero());
  const Eigen::Vector3d rpy = r.vec<3>(n["rpy"], key + ".rpy", Eigen::Vector3d::Zero());
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = xyz;
  // URDF convention: fixed-axis roll, pitch, yaw.
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

void readRobot(const Reader& r, const YAML::Node& n, const std::filesystem::path& dir,
               SceneConfig& c) {
  r.onlyKeys(n, "robot", {"urdf", "tool_frame", "base_pose"});
  if (!n) r.fail("robot", "is required");
  std::filesystem::path urdf = r.text(n["urdf"], "robot.urdf");
  if (urdf.is_relative()) urdf = dir / urdf;
  if (!std::filesystem::is_regular_file(urdf)) {
    r.fail("robot.urdf", "no such file (or not a regular file): " + urdf.string());
  }
  c.robot_urdf = urdf.lexically_normal().string();
  if (n["tool_frame"]) c.tool_frame = r.text(n["tool_frame"], "robot.tool_frame");
  c.world_from_base = poseFrom(r, n["base_pose"], "robot.base_pose");
}

void readTable(const Reader& r, const YAML::Node& n, TableConfig& t) {
  r.onlyKeys(n, "table", {"centre", "size", "rgba"});
  if (!n) return;
  t.centre = r.vec<3>(n["centre"], "table.centre", t.centre);
  t.size = r.vec<3>(n["size"], "table.size", t.size);
  if ((t.size.array() <= 0.0).any()) r.fail("table.size", "extents must be > 0");
  t.rgba = r.rgba(n["rgba"], "table.rgba", t.rgba);
}

void readCylinder(const Reader& r, const YAML::Node& n, CylinderConfig& c) {
  r.onlyKeys(n, "cylinder", {"radius", "length", "mass", "rgba"});
  if (!n) return;
  c.radius = r.positive(n["radius"], "cylinder.radius", c.radius);
  c.length = r.positive(n["length"], "cylinder.length", c.length);
  c.mass = r.positive(n["mass"], "cylinder.mass", c.mass);
  c.rgba = r.rgba(n["rgba"], "cylinder.rgba", c.rgba);
}

void readSpawn(const Reader& r, const YAML::Node& n, SpawnConfig& s) {
  r.onlyKeys(n, "spawn", {"whole_table", "half_table", "fixed", "target_z"});
  if (!n) return;
  const auto whole = n["whole_table"];
  r.onlyKeys(whole, "spawn.whole_table", {"x", "y", "base_centre", "base_radius"});
  if (whole) {
    const auto x = r.range(whole["x"], "spawn.whole_table.x", s.x_min, s.x_max);
    const auto y = r.range(whole["y"], "spawn.whole_table.y", s.y_min, s.y_max);
    s.x_min = x[0], s.x_max = x[1], s.y_min = y[0], s.y_max = y[1];
    s.base_centre = r.vec<2>(whole["base_centre"], "spawn.whole_table.base_centre", s.base_centre);
    s.base_radius = r.number(whole["base_radius"], "spawn.whole_table.base_radius", s.base_radius);
    if (s.base_radius < 0.0) r.fail("spawn.whole_table.base_radius", "must be >= 0");
  }
  const auto half = n["half_table"];
  r.onlyKeys(half, "spawn.half_table", {"y", "radius"});
  if (half) {
    const auto y = r.range(half["y"], "spawn.half_table.y", s.half_y_min, s.half_y_max);
    const auto rad = r.range(half["radius"], "spawn.half_table.radius", s.half_r_min, s.half_r_max);
    s.half_y_min = y[0], s.half_y_max = y[1], s.half_r_min = rad[0], s.half_r_max = rad[1];
    if (s.half_r_min < 0.0) r.fail("spawn.half_table.radius", "must be >= 0");
  }
  s.fixed = r.vec<3>(n["fixed"], "spawn.fixed", s.fixed);
  s.target_z = r.number(n["target_z"], "spawn.target_z", s.target_z);
}

void readPhysics(const Reader& r, const YAML::Node& n, PhysicsConfig& p) {
  r.onlyKeys(n, "physics",
             {"rate_hz", "timeout_s", "gravity", "stable_tolerance_m", "stable_window_s",
              "servo_gain", "max_joint_speed", "max_joint_acceleration", "enforce_velocity_limits",
              "servo_feed_forward", "solver_iterations", "free_solver_iterations",
              "contact_stall_s", "contact_stall_progress", "limits"});
  if (!n) return;
  const auto lim = n["limits"];
  r.onlyKeys(lim, "physics.limits", {"min_rate_hz", "max_rate_hz", "max_timeout_s"});
  if (lim) {
    p.min_rate_hz = r.positive(lim["min_rate_hz"], "physics.limits.min_rate_hz", p.min_rate_hz);
    p.max_rate_hz = r.positive(lim["max_rate_hz"], "physics.limits.max_rate_hz", p.max_rate_hz);
    p.max_timeout_s =
        r.positive(lim["max_timeout_s"], "physics.limits.max_timeout_s", p.max_timeout_s);
    if (!(p.min_rate_hz <= p.max_rate_hz))
      r.fail("physics.limits", "min_rate_hz must not exceed max_rate_hz");
  }
  // A session may ask for max_rate_hz over max_timeout_s in one Execute: the physics steps
  // of one call must stay countable in an int (and runnable in a call's lifetime).
  if (p.min_rate_hz < kMinRateHz) r.fail("physics.limits.min_rate_hz", "must be >= 1 Hz");
  if (p.max_rate_hz > kMaxRateHz) r.fail("physics.limits.max_rate_hz", "must be <= 100000 Hz");
  if (p.max_timeout_s > kMaxTimeoutS) r.fail("physics.limits.max_timeout_s", "must be <= 3600 s");
  p.rate_hz = r.positive(n["rate_hz"], "physics.rate_hz", p.rate_hz);
  if (p.rate_hz < p.min_rate_hz || p.rate_hz > p.max_rate_hz)
    r.fail("physics.rate_hz", "must lie within physics.limits [min_rate_hz, max_rate_hz]");
  p.timeout_s = r.positive(n["timeout_s"], "physics.timeout_s", p.timeout_s);
  if (p.timeout_s > p.max_timeout_s)
    r.fail("physics.timeout_s", "must not exceed physics.limits.max_timeout_s");
  p.gravity = r.number(n["gravity"], "physics.gravity", p.gravity);
  if (p.gravity < 0.0) r.fail("physics.gravity", "must be >= 0 (it points along -z)");
  p.stable_tolerance_m =
      r.positive(n["stable_tolerance_m"], "physics.stable_tolerance_m", p.stable_tolerance_m);
  p.stable_window_s =
      r.positive(n["stable_window_s"], "physics.stable_window_s", p.stable_window_s);
  p.servo_gain = r.positive(n["servo_gain"], "physics.servo_gain", p.servo_gain);
  p.max_joint_speed =
      r.positive(n["max_joint_speed"], "physics.max_joint_speed", p.max_joint_speed);
  p.max_joint_acceleration = r.positive(n["max_joint_acceleration"],
                                        "physics.max_joint_acceleration", p.max_joint_acceleration);
  p.enforce_velocity_limits = r.boolean(
      n["enforce_velocity_limits"], "physics.enforce_velocity_limits", p.enforce_velocity_limits);
  p.solver_iterations =
      r.integer(n["solver_iterations"], "physics.solver_iterations", p.solver_iterations, 1, 1000);
  p.free_solver_iterations =
      r.integer(n["free_solver_iterations"], "physics.free_solver_iterations",
                p.free_solver_iterations, 1, 1000);
  p.servo_feed_forward =
      r.boolean(n["servo_feed_forward"], "physics.servo_feed_forward", p.servo_feed_forward);
  p.contact_stall_s =
      r.positive(n["contact_stall_s"], "physics.contact_stall_s", p.contact_stall_s);
  p.contact_stall_progress = r.positive(n["contact_stall_progress"],
                                        "physics.contact_stall_progress", p.contact_stall_progress);
}

void readCamera(const Reader& r, const YAML::Node& n, SceneConfig& c) {
  r.onlyKeys(n, "camera",
             {"width", "height", "fov_y", "eye", "look_at", "up", "near", "far", "max_width",
              "max_height"});
  if (!n) return;
  CameraParams& cam = c.camera;
  c.max_camera_width = r.integer(n["max_width"], "camera.max_width", c.max_camera_width, 1, 16384);
  c.max_camera_height =
      r.integer(n["max_height"], "camera.max_height", c.max_camera_height, 1, 16384);
  cam.width = r.integer(n["width"], "camera.width", cam.width, 1, c.max_camera_width);
  cam.height = r.integer(n["height"], "camera.height", cam.height, 1, c.max_camera_height);
  cam.fov_y = r.positive(n["fov_y"], "camera.fov_y", cam.fov_y);
  if (cam.fov_y >= std::numbers::pi) r.fail("camera.fov_y", "must be below pi");
  cam.eye = r.vec<3>(n["eye"], "camera.eye", cam.eye);
  cam.look_at = r.vec<3>(n["look_at"], "camera.look_at", cam.look_at);
  cam.up = r.vec<3>(n["up"], "camera.up", cam.up);
  cam.near_plane = r.positive(n["near"], "camera.near", cam.near_plane);
  cam.far_plane = r.positive(n["far"], "camera.far", cam.far_plane);
  if (!(cam.far_plane > cam.near_plane)) r.fail("camera.far", "must exceed camera.near");
  try {
    (void)worldFromCamera(cam);
  } catch (const std::exception& e) {
    r.fail("camera", e.what());
  }
}

// Relations between sections that single values cannot show.
void crossCheck(const Reader& r, const SceneConfig& c) {
  const TableConfig& t = c.table;
  const SpawnConfig& s = c.spawn;
  const double x0 = t.centre.x() - 0.5 * t.size.x(), x1 = t.centre.x() + 0.5 * t.size.x();
  const double y0 = t.centre.y() - 0.5 * t.size.y(), y1 = t.centre.y() + 0.5 * t.size.y();
  const double m = c.cylinder.radius;
  auto on = [&](double x, double y) {
    return x - m >= x0 && x + m <= x1 && y - m >= y0 && y + m <= y1;
  };
  if (!on(s.x_min, s.y_min) || !on(s.x_max, s.y_max))
    r.fail("spawn.whole_table", "region (plus the cylinder radius) must lie on the table top");
  if (!on(s.x_min, s.half_y_min) || !on(s.x_max, s.half_y_max))
    r.fail("spawn.half_table.y", "region (plus the cylinder radius) must lie on the table top");
  if (!on(s.fixed.x(), s.fixed.y())) r.fail("spawn.fixed", "must lie on the table top");
  const double rest_z = t.surfaceZ() + 0.5 * c.cylinder.length;
  if (std::abs(s.target_z - rest_z) > 1e-3)
    r.fail("spawn.target_z",
           "must equal table surface + cylinder length / 2 = " + std::to_string(rest_z));
  if (c.physics.stable_window_s >= c.physics.timeout_s)
    r.fail("physics.stable_window_s", "must be shorter than physics.timeout_s");
}

}  // namespace

TargetArea targetArea(const SceneConfig& scene) {
  const TableConfig& t = scene.table;
  const double r = scene.cylinder.radius;
  return {t.centre.x() - 0.5 * t.size.x() + r, t.centre.x() + 0.5 * t.size.x() - r,
          t.centre.y() - 0.5 * t.size.y() + r, t.centre.y() + 0.5 * t.size.y() - r};
}

std::shared_ptr<const SceneConfig> loadSceneConfig(const std::string& yaml_path) {
  const Reader r(yaml_path);
  // A FIFO or a device would be read without end; a scene is a few kB.
  if (const auto problem = fileProblem(yaml_path, 1 << 20)) r.fail("<file>", *problem);
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    r.fail("<file>", "cannot open the scene file");
  } catch (const YAML::Exception& e) {
    r.fail("<file>", std::string("malformed YAML: ") + e.what());
  }
  r.onlyKeys(root, "", {"robot", "table", "cylinder", "spawn", "physics", "camera"});
  auto c = std::make_shared<SceneConfig>();
  readRobot(r, root["robot"], std::filesystem::path(yaml_path).parent_path(), *c);
  readTable(r, root["table"], c->table);
  readCylinder(r, root["cylinder"], c->cylinder);
  readSpawn(r, root["spawn"], c->spawn);
  readPhysics(r, root["physics"], c->physics);
  readCamera(r, root["camera"], *c);
  crossCheck(r, *c);
  return c;
}

std::string defaultSceneFile() {
  const char* env = std::getenv("REACH_ROBOTS_DIR");
  const std::string dir = (env && *env) ? env : REACH_ROBOTS_DIR;
  return (std::filesystem::path(dir) / "hollie" / "scene.yaml").string();
}

}  // namespace reach::sim
