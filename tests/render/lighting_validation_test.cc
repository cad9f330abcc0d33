#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "test_scene.h"

namespace reach::render::testing {
namespace {

// Each bad value is refused by validateLighting and by both renderers, with a message that
// names the field.
TEST(LightingValidation, EachBadFieldIsRefusedByName) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<std::pair<std::string, std::function<void(sim::Lighting&)>>> cases = {
      {"direction", [&](sim::Lighting& l) { l.direction.x() = nan; }},
      {"direction",
       [&](sim::Lighting& l) {
         l.direction = {0, 0, 0};
       }},
      {"colour", [&](sim::Lighting& l) { l.colour.y() = -0.1f; }},
      {"colour", [&](sim::Lighting& l) { l.colour.z() = 4.5f; }},
      {"colour", [&](sim::Lighting& l) { l.colour.x() = inf; }},
      {"intensity", [&](sim::Lighting& l) { l.intensity = -0.5f; }},
      {"intensity", [&](sim::Lighting& l) { l.intensity = 4.1f; }},
      {"intensity", [&](sim::Lighting& l) { l.intensity = nan; }},
      {"ambient", [&](sim::Lighting& l) { l.ambient = 1.2f; }},
      {"ambient", [&](sim::Lighting& l) { l.ambient = -0.01f; }},
      {"specular", [&](sim::Lighting& l) { l.specular = 2.5f; }},
      {"specular", [&](sim::Lighting& l) { l.specular = nan; }},
      {"shininess", [&](sim::Lighting& l) { l.shininess = 0.5f; }},
      {"shininess", [&](sim::Lighting& l) { l.shininess = 600.0f; }},
      {"background", [&](sim::Lighting& l) { l.background.x() = 1.5f; }},
      {"background", [&](sim::Lighting& l) { l.background.y() = nan; }},
  };
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  const std::vector<sim::PosedShape> scene = {table()};
  for (const auto& [field, spoil] : cases) {
    sim::Lighting l;
    spoil(l);
    try {
      validateLighting(l);
      ADD_FAILURE() << field << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(cpu->render(scene, CameraParams{}, l, false), std::invalid_argument) << field;
    EXPECT_THROW(sharedRenderer().render(scene, CameraParams{}, l, false), std::invalid_argument)
        << field;
  }
}

TEST(LightingValidation, LimitsThemselvesAreAccepted) {
  sim::Lighting l;
  l.direction = {0, 0, -1e-3f};
  l.colour = {0, 4, 4};
  l.intensity = 4;
  l.ambient = 1;
  l.specular = 2;
  l.shininess = 512;
  l.background = {0, 1, 1};
  EXPECT_NO_THROW(validateLighting(l));
  l.intensity = 0;
  l.ambient = 0;
  l.specular = 0;
  l.shininess = 1;
  EXPECT_NO_THROW(validateLighting(l));
}

}  // namespace
}  // namespace reach::render::testing
