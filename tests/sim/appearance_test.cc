// Appearance randomisation in the core: presets within their documented ranges, draws that
// follow the seed alone, validation that names the field, clutter that stays clear of the
// target and stops the arm, and a perturbed camera that moves by what it says.
#include "reach/sim/appearance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>

#include "reach/sim/sim_error.h"
#include "sim_fixture.h"

namespace reach::sim {
namespace {

using namespace testing;

SessionOptions withPreset(AppearancePreset p) {
  SessionOptions o;
  o.appearance.preset = p;
  o.appearance.ranges = presetRanges(p);
  return o;
}

bool inside(double v, const Range& r) { return v >= r.lo - 1e-6 && v <= r.hi + 1e-6; }

TEST(Appearance, PresetNoneIsTheFixedLookAndDrawsNothing) {
  EXPECT_FALSE(AppearanceOptions{}.enabled());
  auto plain = makeWorld(5);
  auto none = makeWorld(5, withPreset(AppearancePreset::kNone));
  plain->reset({});
  none->reset({});
  std::vector<PosedShape> a, b;
  plain->visualShapes(a);
  none->visualShapes(b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].shape.rgba, b[i].shape.rgba);
    EXPECT_FALSE(b[i].shape.texture.any());
  }
  const Appearance& look = none->appearance();
  EXPECT_EQ(look.lighting.direction, Lighting{}.direction);
  EXPECT_TRUE(look.camera.identity());
  EXPECT_FALSE(look.sensor.any());
  EXPECT_TRUE(look.clutter.empty());
}

TEST(Appearance, PresetsValidateAndDrawWithinTheirRanges) {
  for (AppearancePreset p : {AppearancePreset::kMild, AppearancePreset::kStrong}) {
    const AppearanceRanges r = presetRanges(p);
    EXPECT_NO_THROW(validateRanges(r));
    Rng rng(42);
    for (int i = 0; i < 300; ++i) {
      const Appearance a = drawAppearance(r, *hollieScene(), rng);
      const Lighting& l = a.lighting;
      const double cos_tilt = l.direction.normalized().dot(Lighting{}.direction.normalized());
      EXPECT_TRUE(inside(
          std::acos(std::clamp(static_cast<double>(cos_tilt), -1.0, 1.0)) * 180 / std::numbers::pi,
          r.light_tilt_deg));
      EXPECT_TRUE(inside(l.intensity, r.light_intensity));
      EXPECT_TRUE(inside(l.colour.x(), r.light_red) && inside(l.colour.z(), r.light_blue));
      EXPECT_TRUE(inside(l.ambient, r.ambient) && inside(l.specular, r.specular));
      EXPECT_EQ(l.shadows, r.shadows);
      EXPECT_TRUE(inside(a.table_texture.grain, r.table_grain));
      EXPECT_TRUE(inside(a.arm_value, r.arm_value));
      EXPECT_TRUE(inside(static_cast<double>(a.clutter.size()), r.clutter_count));
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(inside(a.camera.shift_m[k], r.camera_shift_m));
        EXPECT_TRUE(inside(a.camera.tilt_deg[k], r.camera_tilt_deg));
      }
      EXPECT_TRUE(inside(a.camera.focal_scale, r.camera_focal_scale));
      EXPECT_TRUE(inside(a.sensor.noise_sigma, r.noise_sigma));
      EXPECT_TRUE(inside(a.sensor.blur_sigma_px, r.blur_sigma_px));
      EXPECT_TRUE(inside(a.sensor.jpeg_quality, r.jpeg_quality));
      // The target stays the only blue: its hue within the range around the scene's blue,
      // every clutter object's hue away from blue.
      const Eigen::Vector4f& c = a.cylinder_rgba;
      EXPECT_GT(c.z(), std::max(c.x(), c.y()));
      for (const ClutterObject& o : a.clutter)
        EXPECT_FALSE(o.shape.rgba.z() > std::max(o.shape.rgba.x(), o.shape.rgba.y()) + 0.05f)
            << o.shape.rgba.transpose();
    }
  }
  EXPECT_EQ(presetNamed("strong"), AppearancePreset::kStrong);
  EXPECT_EQ(presetNamed("loud"), std::nullopt);
}

TEST(Appearance, TheSameSeedDrawsTheSameLookAndTheTargetsDoNotDependOnIt) {
  auto a = makeWorld(9, withPreset(AppearancePreset::kStrong));
  auto b = makeWorld(9, withPreset(AppearancePreset::kStrong));
  auto c = makeWorld(10, withPreset(AppearancePreset::kStrong));
  auto plain = makeWorld(9);
  for (int episode = 0; episode < 5; ++episode) {
    const Observation oa = a->reset({});
    const Observation ob = b->reset({});
    c->reset({});
    EXPECT_EQ(oa.target, plain->reset({}).target);  // randomisation leaves the targets
    EXPECT_EQ(oa.target, ob.target);
    EXPECT_EQ(a->appearance().table_rgba, b->appearance().table_rgba);
    ASSERT_EQ(a->appearance().clutter.size(), b->appearance().clutter.size());
    for (std::size_t i = 0; i < a->appearance().clutter.size(); ++i)
      EXPECT_TRUE(a->appearance().clutter[i].pose.isApprox(b->appearance().clutter[i].pose, 0));
    EXPECT_EQ(a->nextFrameSeed(), b->nextFrameSeed());
  }
  EXPECT_NE(a->appearance().table_rgba, c->appearance().table_rgba);
}

TEST(Appearance, ASeededResetPlacesTheSameClutterWhateverCameBefore) {
  SessionOptions o = withPreset(AppearancePreset::kStrong);
  o.appearance.redraw_per_reset = true;
  auto a = makeWorld(1, o);
  auto b = makeWorld(2, o);
  a->reset({});
  a->reset({});
  a->reset({.mode = TargetMode::kDefault, .target = std::nullopt, .seed = 77});
  b->reset({.mode = TargetMode::kDefault, .target = std::nullopt, .seed = 77});
  EXPECT_EQ(a->appearance().lighting.direction, b->appearance().lighting.direction);
  ASSERT_EQ(a->appearance().clutter.size(), b->appearance().clutter.size());
  for (std::size_t i = 0; i < a->appearance().clutter.size(); ++i)
    EXPECT_TRUE(a->appearance().clutter[i].pose.isApprox(b->appearance().clutter[i].pose, 0));
  EXPECT_EQ(a->nextFrameSeed(), b->nextFrameSeed());
  EXPECT_EQ(a->nextFrameSeed(), b->nextFrameSeed());  // the second frame's too
}

TEST(Appearance, ClutterStandsOnTheTableClearOfTheTargetTheBaseAndEachOther) {
  SessionOptions o = withPreset(AppearancePreset::kStrong);
  o.appearance.ranges.clutter_count = {8, 8};
  auto world = makeWorld(3, o);
  const SceneConfig& scene = *hollieScene();
  const TargetArea area = targetArea(scene);
  int objects = 0;
  for (int episode = 0; episode < 100; ++episode) {
    const Observation obs = world->reset({});
    const auto& clutter = world->appearance().clutter;
    objects += static_cast<int>(clutter.size());
    for (std::size_t i = 0; i < clutter.size(); ++i) {
      const ClutterObject& c = clutter[i];
      const Eigen::Vector2d p = c.pose.translation().head<2>();
      EXPECT_GE((p - obs.target.head<2>()).norm(),
                c.footprint_radius + scene.cylinder.radius + 0.03 - 1e-9);
      EXPECT_GE((p - scene.spawn.base_centre).norm(),
                c.footprint_radius + scene.spawn.base_radius - 1e-9);
      EXPECT_TRUE(area.contains(p.x(), p.y()));
      EXPECT_GT(c.pose.translation().z(), scene.table.surfaceZ());
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((p - clutter[j].pose.translation().head<2>()).norm(),
                  c.footprint_radius + clutter[j].footprint_radius);
    }
  }
  EXPECT_GT(objects, 700);  // nearly all of 8 x 100 find a place
}

TEST(Appearance, ClutterIsSolidTheArmStopsOnIt) {
  // The pose of Contacts.ArmDrivenIntoTheTable: the hand comes down onto the table. Find a
  // seed whose clutter stands where it comes down, then the hand must stop on the object.
  const std::vector<double> q = {0.0, -1.5, 1.5, 0.0, 0.0, 0.0};
  const Eigen::Vector2d hand = hollieFk(q).tool.translation().head<2>();
  SessionOptions o = withPreset(AppearancePreset::kStrong);
  o.appearance.ranges.clutter_count = {8, 8};
  o.appearance.ranges.clutter_size_m = {0.12, 0.12};
  for (std::uint64_t seed = 1; seed < 400; ++seed) {
    auto world = makeWorld(seed, o);
    world->reset({});
    const ClutterObject* under = nullptr;
    for (const ClutterObject& c : world->appearance().clutter)
      if ((c.pose.translation().head<2>() - hand).norm() < 0.3 * c.footprint_radius) under = &c;
    if (!under) continue;
    const StepResult r = world->execute(q, TargetKind::kAbsolute);
    EXPECT_TRUE(r.observation.contacts.arm_clutter) << "seed " << seed;
    EXPECT_GT(lowestPoint(hollieFk(r.observation.q)), under->pose.translation().z() - 0.03);
    auto plain = makeWorld(seed);
    plain->reset({});
    EXPECT_FALSE(plain->execute(q, TargetKind::kAbsolute).observation.contacts.arm_clutter);
    return;
  }
  FAIL() << "no seed put clutter under the hand";
}

// Clutter bodies are rebuilt at every reset: a seeded episode among clutter plays out the same
// after any history, with the ghost marker and with a physical cylinder.
TEST(Appearance, AnEpisodeAmongClutterIsIndependentOfHistory) {
  const std::vector<double> q = {0.3, -1.2, 1.6, 0.2, 0.9, -0.4};  // ends on the table
  const ResetSpec spec{.mode = TargetMode::kDefault, .target = std::nullopt, .seed = 99};
  for (const bool physical : {false, true}) {
    SCOPED_TRACE(physical ? "physical cylinder" : "ghost marker");
    SessionOptions o = withPreset(AppearancePreset::kStrong);
    o.appearance.redraw_per_reset = true;
    o.appearance.ranges.clutter_count = {8, 8};
    o.physical_cylinder = physical;
    auto fresh = makeWorld(1, o);
    fresh->reset(spec);
    const auto expected = fresh->execute(q, TargetKind::kAbsolute).observation;
    auto used = makeWorld(2, o);
    Rng rng(5);
    const std::vector<double> lo(6, -1.5), hi(6, 1.5);
    playRandomEpisodes(*used, 20, rng, lo, hi);
    used->reset(spec);
    const auto got = used->execute(q, TargetKind::kAbsolute).observation;
    EXPECT_EQ(got.flat(), expected.flat());
    EXPECT_EQ(got.qd, expected.qd);
    EXPECT_EQ(got.cylinder, expected.cylinder);
    EXPECT_EQ(got.contacts.arm_clutter, expected.contacts.arm_clutter);
  }
}

TEST(Appearance, ValidationNamesTheFieldAndWhatToFix) {
  const auto message = [](AppearanceRanges r) {
    try {
      validateRanges(r);
    } catch (const SimError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  AppearanceRanges r;
  r.light_intensity = {2, 1};
  EXPECT_NE(message(r).find("appearance.light_intensity: min 2 is above max 1"), std::string::npos)
      << message(r);
  r = {};
  r.noise_sigma = {0, std::nan("")};
  EXPECT_NE(message(r).find("appearance.noise_sigma must be finite"), std::string::npos);
  r = {};
  r.camera_tilt_deg = {-20, 20};
  EXPECT_NE(message(r).find("appearance.camera_tilt_deg [-20, 20] must lie within [-10, 10]"),
            std::string::npos)
      << message(r);
  r = {};
  r.clutter_count = {1.5, 2};
  EXPECT_NE(message(r).find("appearance.clutter_count takes whole numbers"), std::string::npos);
  SessionOptions o;
  o.appearance.ranges.jpeg_quality = {0, 101};
  EXPECT_THROW(makeWorld(1, o), SimError);
}

TEST(Appearance, ShiftHsvKeepsTheIdentityAndTurnsHue) {
  const Eigen::Vector4f brown{0.55f, 0.40f, 0.25f, 1.0f};
  EXPECT_EQ(shiftHsv(brown, 0, 1, 1), brown);
  const Eigen::Vector4f blue{0, 0, 1, 1};
  EXPECT_TRUE(shiftHsv(blue, 120, 1, 1).isApprox(Eigen::Vector4f(1, 0, 0, 1), 1e-6f));
  EXPECT_TRUE(shiftHsv(blue, 0, 0.5, 0.8).isApprox(Eigen::Vector4f(0.4f, 0.4f, 0.8f, 1), 1e-6f));
}

TEST(Appearance, APerturbedCameraMovesByWhatItSays) {
  const CameraParams nominal = hollieScene()->camera;
  EXPECT_EQ(perturbCamera(nominal, {}).eye, nominal.eye);
  CameraPerturbation p;
  p.shift_m = {0.01, -0.02, 0.005};
  p.tilt_deg = {1.0, -2.0, 0.5};
  p.focal_scale = 1.03;
  const CameraParams real = perturbCamera(nominal, p);
  EXPECT_TRUE((real.eye - nominal.eye).isApprox(p.shift_m, 1e-12));
  const Eigen::Matrix3d turn =
      worldFromCamera(nominal).linear().transpose() * worldFromCamera(real).linear();
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(1.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(-2.0 * std::numbers::pi / 180, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.5 * std::numbers::pi / 180, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  EXPECT_TRUE(turn.isApprox(expected, 1e-9)) << turn;
  EXPECT_NEAR(intrinsicsFor(real).fy / intrinsicsFor(nominal).fy, 1.03, 1e-12);
}

std::string formatRange(const Range& r) {
  std::ostringstream s;
  if (r.lo == r.hi) {
    s << r.lo;
  } else {
    s << '[' << r.lo << ", " << r.hi << ']';
  }
  return s.str();
}

// docs/appearance.md's table is what users read: it must be what the code draws.
TEST(Appearance, DocsTableIsTheCodes) {
  std::ifstream in(std::string(REACH_DOCS_DIR) + "/appearance.md");
  ASSERT_TRUE(in) << "docs/appearance.md";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const AppearanceRanges none, mild = presetRanges(AppearancePreset::kMild),
                               strong = presetRanges(AppearancePreset::kStrong);
  for (const RangeField& f : rangeFields()) {
    std::ostringstream row;
    row << "| `" << f.name << "` | [" << f.min << ", " << f.max << ']'
        << (f.integer ? " (whole)" : "") << " | " << formatRange(none.*f.member) << " | "
        << formatRange(mild.*f.member) << " | " << formatRange(strong.*f.member) << " |";
    EXPECT_NE(doc.find(row.str()), std::string::npos) << "docs/appearance.md lacks " << row.str();
  }
  EXPECT_NE(doc.find(std::string("| `shadows` | on/off | off | ") + (mild.shadows ? "on" : "off") +
                     " | " + (strong.shadows ? "on" : "off") + " |"),
            std::string::npos);
}

}  // namespace
}  // namespace reach::sim
