// Many server threads share one Renderer; each must get its own, correct frame.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "reach/common/camera.h"
#include "reach/common/rng.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

TEST(Concurrency, FourThreadsGetTheirOwnCorrectImages) {
  Renderer& renderer = sharedRenderer();
  constexpr int kThreads = 4;
  constexpr int kFramesEach = 30;
  std::atomic<int> good{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      Rng rng = Rng::derived(7, static_cast<std::uint64_t>(t));
      CameraParams camera;
      camera.width = 96 + 24 * t;  // different sizes force framebuffer reallocation
      camera.height = camera.width;
      const Intrinsics k = intrinsicsFor(camera);
      const Eigen::Isometry3d world_from_cam = worldFromCamera(camera);
      std::vector<sim::PosedShape> scene = {table(), target(0, 0)};
      Image image;
      for (int i = 0; i < kFramesEach; ++i) {
        const double x = rng.uniform(-0.4, 0.4), y = rng.uniform(-0.4, 0.4);
        scene[1] = target(x, y);
        renderer.renderInto(scene, camera, i % 2 == 0, image);
        const auto blob = findBlob(image, isBlue);
        const Eigen::Vector2d expected = *project(k, world_from_cam, {x, y, kTargetCentreZ});
        const bool size_ok = image.width == camera.width && image.height == camera.height &&
                             image.depth.empty() == (i % 2 != 0);
        if (size_ok && blob && (blob->centre - expected).norm() < 2.0) ++good;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(good.load(), kThreads * kFramesEach);
}

TEST(Concurrency, SeparateRenderersCoexist) {
  auto a = Renderer::create();
  auto b = Renderer::create();
  const std::vector<sim::PosedShape> scene = {table(), target(0.2, 0.2)};
  const Image ia = a->render(scene, CameraParams{}, false);
  b.reset();  // tearing one down must not disturb the other's context
  const Image ia2 = a->render(scene, CameraParams{}, false);
  EXPECT_EQ(ia.rgb, ia2.rgb);
  EXPECT_TRUE(findBlob(ia2, isBlue).has_value());
}

}  // namespace
}  // namespace reach::render::testing
