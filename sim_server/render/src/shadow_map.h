#pragma once
// Shadow mapping for the directional light, shared by both renderers: where the light's
// orthographic camera goes, the CPU's shadow map, and the lookup (once in GLSL, once in C++,
// side by side in shadow_map.cc so that the two stay in step).
//
// The map holds the depth of the faces turned AWAY from the light (front faces culled): a lit
// surface then compares against the far side of its own solid, not against itself, so flat lit
// surfaces cannot self-shadow (no acne) whatever the depth precision; a small slope-scaled bias
// covers the rims where front and back faces meet.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <vector>

#include "reach/sim/geometry.h"

namespace reach::render {

// Square map side for a frame: about one texel per image pixel across (the next power of two),
// 128 to 1024.
int shadowMapSide(int width, int height);

struct LightCamera {
  int side = 0;  // 0: nothing to shadow (no shapes)
  // Orthographic, fitted to the bounding box of the drawn shapes; GL clip space.
  Eigen::Matrix4d clip_from_world = Eigen::Matrix4d::Identity();
  // World -> (x, y) in texels (GL window axes: row 0 at the bottom, centres at i + 0.5), z the
  // window depth in [0, 1], 0 nearest the light.
  Eigen::Matrix4d window_from_world = Eigen::Matrix4d::Identity();
  float bias_constant = 0.0f;  // window-depth units
  float bias_slope = 0.0f;     // times tan(angle between normal and light)
};

// to_light: unit.
LightCamera fitLightCamera(std::span<const sim::PosedShape> shapes, const Eigen::Vector3f& to_light,
                           int side);

// The same map the GL pass renders, rasterised on the CPU (rows as GL's: row 0 at the bottom).
class CpuShadowMap {
 public:
  // Clears to the far plane; keeps the buffer when the side repeats.
  void reset(const LightCamera& camera);
  // A triangle in window coordinates (x, y, depth) as window_from_world maps them; front faces
  // (counter-clockwise in GL window axes) are culled, as in the GL pass.
  void drawTriangle(const std::array<Eigen::Vector3d, 3>& window);
  // 1: fully lit, 0: in shadow, between at a shadow's edge (2 x 2 taps, bilinear weights).
  // cos_to_light: the surface normal's cosine with the light, > 0.
  float lit(const Eigen::Vector3f& world, float cos_to_light) const;
  const LightCamera& camera() const { return camera_; }

 private:
  LightCamera camera_;
  Eigen::Matrix4f window_from_world_;
  std::vector<float> depth_;
};

// GLSL defining `float shadowLit(vec3 world, float cos_to_light)` over the uniforms
// u_shadow_map (sampler2D on the depth texture, no compare mode), u_shadow_from_world
// (window_from_world), u_shadow_side and u_shadow_bias (constant, slope).
extern const char* const kShadowLookupGlsl;

}  // namespace reach::render
