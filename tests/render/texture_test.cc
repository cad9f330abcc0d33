// Procedural surface textures (sim::SurfaceTexture): a function of the world position, the
// same in both renderers, set by its seed, brightness-neutral on average, and absent when
// grain and stains are zero.
#include <gtest/gtest.h>

#include <cmath>

#include "reach/common/rng.h"
#include "surface_texture.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

std::unique_ptr<Renderer> cpuRenderer() { return Renderer::create(Renderer::Backend::kCpu); }

std::vector<sim::PosedShape> texturedTable(const sim::SurfaceTexture& texture) {
  std::vector<sim::PosedShape> shapes = {table()};
  shapes[0].shape.texture = texture;
  return shapes;
}

double meanRed(const Image& im) {
  double sum = 0;
  for (std::size_t p = 0; p < im.rgb.size(); p += 3) sum += im.rgb[p];
  return sum / (im.rgb.size() / 3);
}

TEST(Texture, SeedDecidesThePattern) {
  auto cpu = cpuRenderer();
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image a = r->render(texturedTable({0.3f, 0.3f, 0.05f, 1}), CameraParams{}, false);
    const Image again = r->render(texturedTable({0.3f, 0.3f, 0.05f, 1}), CameraParams{}, false);
    const Image b = r->render(texturedTable({0.3f, 0.3f, 0.05f, 2}), CameraParams{}, false);
    EXPECT_EQ(a.rgb, again.rgb) << r->description();
    int differ = 0;
    for (std::size_t p = 0; p < a.rgb.size(); p += 3) differ += a.rgb[p] != b.rgb[p];
    EXPECT_GT(differ, static_cast<int>(a.rgb.size() / 3 / 2)) << r->description();
  }
}

TEST(Texture, ZeroGrainAndStainsIsThePlainColour) {
  auto cpu = cpuRenderer();
  std::vector<sim::PosedShape> shapes = armScene();
  const Image plain_cpu = cpu->render(shapes, CameraParams{}, true);
  const Image plain_gl = sharedRenderer().render(shapes, CameraParams{}, true);
  for (auto& s : shapes) s.shape.texture = {0.0f, 0.0f, 0.01f, 99};
  EXPECT_EQ(cpu->render(shapes, CameraParams{}, true).rgb, plain_cpu.rgb);
  EXPECT_EQ(sharedRenderer().render(shapes, CameraParams{}, true).rgb, plain_gl.rgb);
}

// Streaks swing both ways around the colour and stains cover a minority: the mean stays
// within a few per cent of the untextured table.
TEST(Texture, MeanBrightnessStaysNearThePlainColour) {
  auto cpu = cpuRenderer();
  CameraParams camera;
  camera.width = camera.height = 200;
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const double plain = meanRed(r->render(texturedTable({}), camera, false));
    for (std::uint32_t seed : {3u, 4u, 5u}) {
      const double textured =
          meanRed(r->render(texturedTable({0.3f, 0.3f, 0.05f, seed}), camera, false));
      EXPECT_NEAR(textured / plain, 1.0, 0.05) << r->description() << " seed " << seed;
    }
  }
}

// The pattern belongs to the world point, not to the pixel: seen from two cameras, each table
// point is the plain colour times textureFactor at that point.
TEST(Texture, PatternIsAFunctionOfTheWorldPosition) {
  const sim::SurfaceTexture texture{0.3f, 0.4f, 0.05f, 11};
  const TextureTerms terms = textureTerms(texture);
  const CameraParams oblique = obliqueCamera(160, 160);
  auto cpu = cpuRenderer();
  Rng rng(8);
  for (const CameraParams& camera : {CameraParams{}, oblique}) {
    const Intrinsics k = intrinsicsFor(camera);
    const Eigen::Isometry3d world_from_cam = worldFromCamera(camera);
    for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
      const Image plain = r->render(texturedTable({}), camera, false);
      const Image im = r->render(texturedTable(texture), camera, false);
      for (int i = 0; i < 40; ++i) {
        const int col = static_cast<int>(rng.uniform(10, camera.width - 10));
        const int row = static_cast<int>(rng.uniform(camera.height / 2, camera.height - 10));
        // Where the pixel centre's ray meets the table top.
        const Eigen::Vector3d ray =
            world_from_cam.linear() *
            Eigen::Vector3d((col + 0.5 - k.cx) / k.fx, (row + 0.5 - k.cy) / k.fy, 1);
        const Eigen::Vector3d eye = world_from_cam.translation();
        const Eigen::Vector3d hit = eye + (kTableTopZ - eye.z()) / ray.z() * ray;
        if (std::abs(hit.x()) > 0.6 || std::abs(hit.y()) > 0.6) continue;
        const std::size_t p = (static_cast<std::size_t>(row) * camera.width + col) * 3;
        const float f = textureFactor(hit.cast<float>(), terms);
        EXPECT_NEAR(im.rgb[p], plain.rgb[p] * f, 2.0)
            << r->description() << " at " << hit.transpose();
      }
    }
  }
}

// Streaks run along world x: the pattern changes several times faster across y than along x.
// Stains darken a minority of the surface.
TEST(Texture, StreaksAlongXAndFewStains) {
  const TextureTerms grain = textureTerms({0.3f, 0.0f, 0.05f, 1});
  const TextureTerms stains = textureTerms({0.0f, 0.5f, 0.05f, 1});
  Rng rng(4);
  double along_x = 0, along_y = 0;
  int stained = 0;
  constexpr int kPoints = 4000;
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector3f p(static_cast<float>(rng.uniform(-0.65, 0.65)),
                            static_cast<float>(rng.uniform(-0.65, 0.65)), 1.0625f);
    const float f = textureFactor(p, grain);
    along_x += std::abs(textureFactor(p + Eigen::Vector3f(0.01f, 0, 0), grain) - f);
    along_y += std::abs(textureFactor(p + Eigen::Vector3f(0, 0.01f, 0), grain) - f);
    stained += textureFactor(p, stains) < 0.99f;
  }
  EXPECT_GT(along_y, 4 * along_x);
  EXPECT_GT(stained, kPoints / 50);
  EXPECT_LT(stained, kPoints / 3);
}

}  // namespace
}  // namespace reach::render::testing
