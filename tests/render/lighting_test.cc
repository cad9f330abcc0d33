// The configurable light (view_conditions.h): the formula on a surface of known normal, the
// specular highlight where it must be, the background, determinism, and the CPU rasteriser
// against OpenGL with every option on.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reach/common/rng.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

std::unique_ptr<Renderer> cpuRenderer() { return Renderer::create(Renderer::Backend::kCpu); }

const std::uint8_t* pixel(const Image& im, const Eigen::Vector2d& uv) {
  const int c = static_cast<int>(uv.x()), r = static_cast<int>(uv.y());
  return &im.rgb[(static_cast<std::size_t>(r) * im.width + c) * 3];
}

Eigen::Vector2d pixelOf(const CameraParams& camera, const Eigen::Vector3d& world) {
  return *project(intrinsicsFor(camera), worldFromCamera(camera), world);
}

int level(float v) { return static_cast<int>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

// A flat box top facing straight up under the camera: n = +z, so lambert = l.z.
TEST(Lighting, BrightnessFollowsIntensityAmbientAndColour) {
  const Eigen::Vector4f rgba(0.5f, 0.4f, 0.3f, 1.0f);
  const std::vector<sim::PosedShape> shapes = {box({0.05, -0.05, 1.2}, {0.3, 0.3, 0.1}, rgba)};
  const CameraParams camera;
  const Eigen::Vector2d uv = pixelOf(camera, {0.05, -0.05, 1.25});
  auto cpu = cpuRenderer();
  std::vector<sim::Lighting> lights(5);
  lights[1].intensity = 0.5f;
  lights[2].intensity = 1.7f;
  lights[2].direction = {-0.4f, 0.2f, 0.7f};
  lights[3].ambient = 0.8f;
  lights[3].colour = {1.0f, 0.8f, 0.6f};
  lights[4].ambient = 0.05f;
  lights[4].intensity = 2.5f;
  lights[4].colour = {0.5f, 1.2f, 0.9f};
  for (const sim::Lighting& l : lights) {
    const float lambert = l.direction.normalized().z();
    for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
      const Image im = r->render(shapes, camera, l, false);
      const std::uint8_t* p = pixel(im, uv);
      for (int k = 0; k < 3; ++k) {
        const float want =
            rgba[k] * l.colour[k] * (l.ambient + l.intensity * (1 - l.ambient) * lambert);
        EXPECT_NEAR(p[k], level(want), 1)
            << r->description() << " channel " << k << " intensity " << l.intensity;
      }
    }
  }
}

// Light straight up and the eye straight above a point of a flat top: n.h = 1 there, so
// the highlight adds specular * intensity * colour; half a metre aside n.h^256 is ~0.03.
TEST(Lighting, SpecularHighlightOnlyWhereTheHalfVectorMeetsTheNormal) {
  const Eigen::Vector4f grey(0.3f, 0.3f, 0.3f, 1.0f);
  const std::vector<sim::PosedShape> shapes = {box({0, 0, 1.0}, {1.3, 1.3, 0.1}, grey)};
  CameraParams camera;
  camera.eye = {0, 0, 2.5};
  camera.look_at = {0, 0, 1.0};
  camera.fov_y = 1.0;
  camera.width = camera.height = 160;
  sim::Lighting l;
  l.direction = {0, 0, 1};
  l.specular = 0.4f;
  l.shininess = 256.0f;
  sim::Lighting matte = l;
  matte.specular = 0.0f;
  const Eigen::Vector2d centre = pixelOf(camera, {0, 0, 1.05});
  const Eigen::Vector2d aside = pixelOf(camera, {0.45, 0.3, 1.05});
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image shiny = r->render(shapes, camera, l, false);
    const Image plain = r->render(shapes, camera, matte, false);
    EXPECT_NEAR(pixel(plain, centre)[0], level(0.3f), 1) << r->description();
    EXPECT_NEAR(pixel(shiny, centre)[0], level(0.3f + 0.4f), 1) << r->description();
    EXPECT_LE(pixel(shiny, aside)[0] - pixel(plain, aside)[0], 2) << r->description();
    // The brightest pixel of the frame is the one under the eye.
    int best = 0;
    Eigen::Vector2d at(0, 0);
    for (int row = 0; row < shiny.height; ++row) {
      for (int col = 0; col < shiny.width; ++col) {
        const int v = pixel(shiny, {col + 0.5, row + 0.5})[0];
        if (v > best) best = v, at = {col + 0.5, row + 0.5};
      }
    }
    EXPECT_LT((at - centre).norm(), 3.0) << r->description();
  }
}

TEST(Lighting, BackgroundIsTheLightingsColour) {
  sim::Lighting l;
  l.background = {0.1f, 0.5f, 0.9f};
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image im = r->render({}, CameraParams{}, l, false);
    for (std::size_t p = 0; p < im.rgb.size(); p += 3) {
      ASSERT_EQ(im.rgb[p], level(0.1f));
      ASSERT_EQ(im.rgb[p + 1], level(0.5f));
      ASSERT_EQ(im.rgb[p + 2], level(0.9f));
    }
  }
}

// Everything that appearance randomisation turns on at once.
sim::Lighting everythingOn(Rng& rng) {
  sim::Lighting l;
  l.direction = {static_cast<float>(rng.uniform(-0.6, 0.6)),
                 static_cast<float>(rng.uniform(-0.6, 0.6)), 1.0f};
  l.colour = {static_cast<float>(rng.uniform(0.8, 1.2)), static_cast<float>(rng.uniform(0.8, 1.2)),
              static_cast<float>(rng.uniform(0.8, 1.2))};
  l.intensity = static_cast<float>(rng.uniform(0.7, 1.3));
  l.ambient = static_cast<float>(rng.uniform(0.2, 0.5));
  l.specular = static_cast<float>(rng.uniform(0.2, 0.8));
  l.shininess = static_cast<float>(rng.uniform(8, 64));
  l.shadows = true;
  l.background = {0.3f, 0.5f, 0.7f};
  return l;
}

std::vector<sim::PosedShape> texturedArmScene(std::uint32_t seed) {
  std::vector<sim::PosedShape> shapes = armScene();
  shapes[0].shape.texture = {0.25f, 0.35f, 0.05f, seed};
  shapes[2].shape.texture = {0.2f, 0.0f, 0.02f, seed + 1};  // an arm link
  return shapes;
}

TEST(Lighting, SameInputsGiveTheSameFrame) {
  Rng rng(5);
  const sim::Lighting l = everythingOn(rng);
  const auto shapes = texturedArmScene(3);
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image a = r->render(shapes, CameraParams{}, l, true);
    const Image b = r->render(shapes, CameraParams{}, l, true);
    EXPECT_EQ(a.rgb, b.rgb) << r->description();
    EXPECT_EQ(a.depth, b.depth) << r->description();
  }
}

// As cpu_renderer_test.cc's comparison, with shadows, specular and textures on: rounding,
// ties on edges and shadow-map texels on the other side of a comparison.
TEST(Lighting, CpuDrawsWhatOpenGlDrawsWithEverythingOn) {
  auto cpu = cpuRenderer();
  Rng rng(29);
  const CameraParams oblique = obliqueCamera(160, 100);
  CameraParams large;
  large.width = large.height = 480;
  for (const CameraParams& camera : {CameraParams{}, oblique, large}) {
    for (int k = 0; k < 3; ++k) {
      const sim::Lighting l = everythingOn(rng);
      const auto shapes = texturedArmScene(static_cast<std::uint32_t>(k));
      const Image gl = sharedRenderer().render(shapes, camera, l, false);
      const Image mine = cpu->render(shapes, camera, l, false);
      ASSERT_EQ(mine.rgb.size(), gl.rgb.size());
      const std::size_t pixels = gl.rgb.size() / 3;
      double sum = 0.0;
      std::size_t off = 0;
      int worst = 0;
      for (std::size_t p = 0; p < pixels; ++p) {
        int d = 0;
        for (int c = 0; c < 3; ++c) {
          d = std::max(d, std::abs(gl.rgb[3 * p + c] - mine.rgb[3 * p + c]));
          sum += std::abs(gl.rgb[3 * p + c] - mine.rgb[3 * p + c]);
        }
        off += d > 3;
        worst = std::max(worst, d);
      }
      const double mean = sum / (3.0 * pixels);
      EXPECT_LT(mean, 0.5) << camera.width << " scene " << k;
      EXPECT_LT(off, pixels / 100) << camera.width << " scene " << k;
      RecordProperty("mean_abs_" + std::to_string(camera.width) + "_" + std::to_string(k),
                     std::to_string(mean));
      std::printf(
          "%dx%d scene %d: mean |gl - cpu| %.4f levels, %zu of %zu pixels > 3 levels, "
          "worst %d\n",
          camera.width, camera.height, k, mean, off, pixels, worst);
    }
  }
}

}  // namespace
}  // namespace reach::render::testing
