#pragma once
// The procedural surface pattern of sim::SurfaceTexture, once in GLSL and once in C++, side by
// side in surface_texture.cc so that the two stay in step: both renderers must draw the same
// pattern (up to float rounding).
#include <Eigen/Core>
#include <cstdint>

#include "reach/sim/geometry.h"

namespace reach::render {

// A texture's constants as both renderers use them (the shader gets these as uniforms).
struct TextureTerms {
  float grain = 0.0f;
  float stains = 0.0f;
  Eigen::Vector3f streak_scale{0, 0, 0};  // world -> streak noise cells
  float stain_scale = 0.0f;               // world -> stain noise cells
  std::uint32_t streak_seed = 0, stain_seed = 0;
};

TextureTerms textureTerms(const sim::SurfaceTexture& texture);

// The albedo factor at a world point: (1 + grain * streak) * (1 - stains * stain).
float textureFactor(const Eigen::Vector3f& world, const TextureTerms& t);

// GLSL defining `float textureFactor(vec3 world)` over the uniforms u_tex_grain, u_tex_stains,
// u_tex_streak_scale, u_tex_stain_scale, u_tex_streak_seed and u_tex_stain_seed.
extern const char* const kSurfaceTextureGlsl;

}  // namespace reach::render
