#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <vector>

#include "test_scene.h"

namespace reach::render::testing {
namespace {

void expectRejected(const CameraParams& camera) {
  const std::vector<sim::PosedShape> scene = {table()};
  EXPECT_THROW(sharedRenderer().render(scene, camera, false), std::invalid_argument);
}

TEST(Validation, SizesOutsideLimitsAreRejected) {
  for (const auto& [w, h] : {std::pair{0, 120}, {120, 0}, {-5, 10}, {4097, 10}, {10, 5000}}) {
    CameraParams c;
    c.width = w;
    c.height = h;
    expectRejected(c);
  }
}

TEST(Validation, NonFiniteCameraValuesAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CameraParams c;
  c.eye.x() = nan;
  expectRejected(c);
  c = {};
  c.look_at.z() = inf;
  expectRejected(c);
  c = {};
  c.up.y() = nan;
  expectRejected(c);
  c = {};
  c.fov_y = nan;
  expectRejected(c);
  c = {};
  c.near_plane = 2.0;
  c.far_plane = 1.0;
  expectRejected(c);
  c = {};
  c.up = {0, 0, 1};  // parallel to the view direction
  expectRejected(c);
}

TEST(Validation, MessageNamesTheProblem) {
  CameraParams c;
  c.width = 0;
  try {
    validateCamera(c);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x120"), std::string::npos) << e.what();
  }
}

TEST(Validation, ExtremeButValidSizesRender) {
  CameraParams c;
  c.width = 1;
  c.height = 4096;
  const std::vector<sim::PosedShape> scene = {table()};
  const Image image = sharedRenderer().render(scene, c, false);
  EXPECT_EQ(image.rgb.size(), static_cast<std::size_t>(4096 * 3));
  // A rejected request must leave the renderer usable.
  c.width = 0;
  expectRejected(c);
  const Image again = sharedRenderer().render(scene, CameraParams{}, false);
  EXPECT_EQ(again.width, 120);
}

TEST(Validation, DescriptionNamesTheGlRenderer) {
  EXPECT_FALSE(sharedRenderer().description().empty());
  EXPECT_EQ(sharedRenderer().description().find("unknown"), std::string::npos);
}

}  // namespace
}  // namespace reach::render::testing
