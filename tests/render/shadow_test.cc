// Shadow mapping (Lighting::shadows): shadows fall where the light's rays are blocked, nowhere
// else, not at all when off, and lit flat surfaces do not shadow themselves (no acne).
#include <gtest/gtest.h>

#include <cmath>

#include "test_scene.h"

namespace reach::render::testing {
namespace {

const Eigen::Vector3f kTableRgb(0.55f, 0.35f, 0.2f);  // test_scene.cc's table

std::unique_ptr<Renderer> cpuRenderer() { return Renderer::create(Renderer::Backend::kCpu); }

const std::uint8_t* pixelAt(const Image& im, const CameraParams& camera,
                            const Eigen::Vector3d& world) {
  const Eigen::Vector2d uv = *project(intrinsicsFor(camera), worldFromCamera(camera), world);
  const int c = static_cast<int>(uv.x()), r = static_cast<int>(uv.y());
  return &im.rgb[(static_cast<std::size_t>(r) * im.width + c) * 3];
}

int level(float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

sim::Lighting shadowing(const Eigen::Vector3f& direction) {
  sim::Lighting l;
  l.direction = direction;
  l.shadows = true;
  return l;
}

// A box floating above the table: the table point where the ray from the light through the
// box's centre lands keeps only the ambient share; a point well away keeps all of its light.
TEST(Shadows, FloatingBoxShadowsTheTableWhereTheLightsRayLands) {
  const Eigen::Vector3d centre(0.2, 0.2, 1.3);
  const std::vector<sim::PosedShape> shapes = {table(),
                                               box(centre, {0.1, 0.1, 0.1}, {0.8f, 0.1f, 0.1f, 1})};
  const sim::Lighting on = shadowing({0.3f, 0.3f, 1.0f});
  sim::Lighting off = on;
  off.shadows = false;
  const Eigen::Vector3d d = on.direction.cast<double>();
  const Eigen::Vector3d shadowed = centre - (centre.z() - kTableTopZ) / d.z() * d;
  const Eigen::Vector3d away(-0.3, -0.3, kTableTopZ);
  const float lambert = on.direction.normalized().z();
  const CameraParams camera;
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image with = r->render(shapes, camera, on, false);
    const Image without = r->render(shapes, camera, off, false);
    const std::uint8_t* dark = pixelAt(with, camera, shadowed);
    const std::uint8_t* lit = pixelAt(without, camera, shadowed);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(dark[k], level(kTableRgb[k] * on.ambient), 2) << r->description();
      EXPECT_NEAR(lit[k], level(kTableRgb[k] * (on.ambient + (1 - on.ambient) * lambert)), 1)
          << r->description();
      EXPECT_EQ(pixelAt(with, camera, away)[k], pixelAt(without, camera, away)[k])
          << r->description();
    }
    // The shadow is about the box's outline along the light: top plus the two lit sides,
    // 0.016 m^2, some 216 pixels of this camera; everything else is exactly as without.
    int darker = 0, brighter = 0;
    for (std::size_t p = 0; p < with.rgb.size(); ++p) {
      darker += with.rgb[p] + 1 < without.rgb[p] && p % 3 == 0;
      brighter += with.rgb[p] > without.rgb[p];
    }
    EXPECT_GT(darker, 150) << r->description();
    EXPECT_LT(darker, 300) << r->description();
    EXPECT_EQ(brighter, 0) << r->description();
  }
}

// Lit flat surfaces compare against their solid's far side, so however the light falls the
// table alone looks exactly as without shadows.
TEST(Shadows, NoAcneOnALitFlatTable) {
  const std::vector<sim::PosedShape> shapes = {table()};
  const CameraParams oblique = obliqueCamera(200, 150);
  auto cpu = cpuRenderer();
  for (const Eigen::Vector3f& dir :
       {Eigen::Vector3f(0.25f, 0.15f, 1.0f), Eigen::Vector3f(0.9f, 0.4f, 0.35f),
        Eigen::Vector3f(-0.2f, 1.0f, 0.12f)}) {
    sim::Lighting on = shadowing(dir);
    on.specular = 0.0f;
    sim::Lighting off = on;
    off.shadows = false;
    for (const CameraParams& camera : {CameraParams{}, oblique}) {
      for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
        const Image with = r->render(shapes, camera, on, false);
        const Image without = r->render(shapes, camera, off, false);
        int off_by = 0;
        for (std::size_t p = 0; p < with.rgb.size(); ++p) {
          off_by = std::max(off_by, std::abs(with.rgb[p] - without.rgb[p]));
        }
        EXPECT_LE(off_by, 1) << r->description() << " light " << dir.transpose();
        // Untextured and flat under a directional light: one colour for the whole top.
        const std::uint8_t* centre = pixelAt(with, camera, {0.0, 0.0, kTableTopZ});
        const std::uint8_t* corner = pixelAt(with, camera, {0.4, 0.3, kTableTopZ});
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(centre[k], corner[k], 1) << r->description();
      }
    }
  }
}

TEST(Shadows, TheArmShadowsTheTableOnlyWhenAsked) {
  const auto shapes = armScene();
  const sim::Lighting on = shadowing({0.5f, 0.3f, 1.0f});
  sim::Lighting off = on;
  off.shadows = false;
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image with = r->render(shapes, CameraParams{}, on, false);
    const Image without = r->render(shapes, CameraParams{}, off, false);
    const Image plain = r->render(shapes, CameraParams{}, false);
    int darker = 0;
    for (std::size_t p = 0; p < with.rgb.size(); p += 3) darker += with.rgb[p] + 3 < without.rgb[p];
    EXPECT_GT(darker, 100) << r->description();
    EXPECT_NE(without.rgb, plain.rgb);  // another light direction, but no shadows
  }
}

// The target stands on the table: its shadow starts at its foot, on the side away from the
// light.
TEST(Shadows, TargetCastsItsShadowAwayFromTheLight) {
  const std::vector<sim::PosedShape> shapes = {table(), target(0.1, 0.1)};
  const sim::Lighting on = shadowing({1.0f, 0.0f, 1.0f});
  const CameraParams camera;
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image im = r->render(shapes, camera, on, false);
    // 45 degrees: the 11.5 cm target's shadow reaches 11.5 cm towards -x from its foot.
    const std::uint8_t* behind = pixelAt(im, camera, {0.1 - kTargetRadius - 0.05, 0.1, kTableTopZ});
    const std::uint8_t* front = pixelAt(im, camera, {0.1 + kTargetRadius + 0.05, 0.1, kTableTopZ});
    EXPECT_NEAR(behind[0], level(kTableRgb[0] * on.ambient), 2) << r->description();
    EXPECT_GT(front[0], behind[0] + 40) << r->description();
  }
}

}  // namespace
}  // namespace reach::render::testing
