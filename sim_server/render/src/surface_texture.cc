// Value noise on an integer lattice: each cell corner gets a hash of its coordinates and the
// seed, the noise is the smoothstep-weighted trilinear blend of the corners around a point.
// Everything is 32-bit (uint wrap-around, float) so that GLSL and C++ compute the same values;
// change one side only together with the other.
#include "surface_texture.h"

#include <algorithm>
#include <cmath>

namespace reach::render {

const char* const kSurfaceTextureGlsl = R"(
uniform float u_tex_grain;
uniform float u_tex_stains;
uniform vec3 u_tex_streak_scale;
uniform float u_tex_stain_scale;
uniform uint u_tex_streak_seed;
uniform uint u_tex_stain_seed;

uint texMix(uint h) {
  h ^= h >> 16u;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13u;
  h *= 0xC2B2AE35u;
  h ^= h >> 16u;
  return h;
}

float texCorner(uint hx, uint hy, uint hz) {
  return float(texMix(hx ^ hy ^ hz) >> 8u) * (1.0 / 16777216.0);
}

float texLerp(float a, float b, float t) { return a + (b - a) * t; }

float texNoise(vec3 p, uint seed) {
  p = clamp(p, -1.0e9, 1.0e9);
  vec3 i = floor(p);
  vec3 f = p - i;
  vec3 u = f * f * (3.0 - 2.0 * f);
  uvec3 c = uvec3(ivec3(i));
  uint x0 = c.x * 0x8DA6B343u ^ seed, x1 = (c.x + 1u) * 0x8DA6B343u ^ seed;
  uint y0 = c.y * 0xD8163841u, y1 = (c.y + 1u) * 0xD8163841u;
  uint z0 = c.z * 0xCB1AB31Fu, z1 = (c.z + 1u) * 0xCB1AB31Fu;
  float a = texLerp(texCorner(x0, y0, z0), texCorner(x1, y0, z0), u.x);
  float b = texLerp(texCorner(x0, y1, z0), texCorner(x1, y1, z0), u.x);
  float c0 = texLerp(texCorner(x0, y0, z1), texCorner(x1, y0, z1), u.x);
  float d = texLerp(texCorner(x0, y1, z1), texCorner(x1, y1, z1), u.x);
  return texLerp(texLerp(a, b, u.y), texLerp(c0, d, u.y), u.z);
}

float textureFactor(vec3 world) {
  float streak = 2.0 * texNoise(world * u_tex_streak_scale, u_tex_streak_seed) - 1.0;
  float m = texNoise(world * u_tex_stain_scale, u_tex_stain_seed);
  float t = clamp((m - 0.7) * 6.6666667, 0.0, 1.0);
  float stain = t * t * (3.0 - 2.0 * t);
  return (1.0 + u_tex_grain * streak) * (1.0 - u_tex_stains * stain);
}
)";

namespace {

std::uint32_t texMix(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

float texCorner(std::uint32_t hx, std::uint32_t hy, std::uint32_t hz) {
  return static_cast<float>(texMix(hx ^ hy ^ hz) >> 8) * (1.0f / 16777216.0f);
}

float texLerp(float a, float b, float t) { return a + (b - a) * t; }

// Float to int as GLSL's int(floor(x)) for |x| < 2^31 (the clamp keeps x there).
std::uint32_t cell(float floored) {
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(floored));
}

float texNoise(Eigen::Vector3f p, std::uint32_t seed) {
  p = p.cwiseMax(-1.0e9f).cwiseMin(1.0e9f);
  const Eigen::Vector3f i(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
  const Eigen::Vector3f f = p - i;
  const Eigen::Vector3f u =
      f.cwiseProduct(f).cwiseProduct(Eigen::Vector3f::Constant(3.0f) - 2.0f * f);
  const std::uint32_t cx = cell(i.x()), cy = cell(i.y()), cz = cell(i.z());
  const std::uint32_t x0 = (cx * 0x8DA6B343u) ^ seed, x1 = ((cx + 1u) * 0x8DA6B343u) ^ seed;
  const std::uint32_t y0 = cy * 0xD8163841u, y1 = (cy + 1u) * 0xD8163841u;
  const std::uint32_t z0 = cz * 0xCB1AB31Fu, z1 = (cz + 1u) * 0xCB1AB31Fu;
  const float a = texLerp(texCorner(x0, y0, z0), texCorner(x1, y0, z0), u.x());
  const float b = texLerp(texCorner(x0, y1, z0), texCorner(x1, y1, z0), u.x());
  const float c = texLerp(texCorner(x0, y0, z1), texCorner(x1, y0, z1), u.x());
  const float d = texLerp(texCorner(x0, y1, z1), texCorner(x1, y1, z1), u.x());
  return texLerp(texLerp(a, b, u.y()), texLerp(c, d, u.y()), u.z());
}

}  // namespace

TextureTerms textureTerms(const sim::SurfaceTexture& texture) {
  TextureTerms t;
  t.grain = texture.grain;
  t.stains = texture.stains;
  // A tenth of a millimetre at least: finer cells would alias into noise per pixel anyway.
  const float cell_m = std::max(texture.scale_m, 1e-4f);
  // Streaks: long along x (wood grain), stains: blobs a few cells wide.
  t.streak_scale = {1.0f / (8.0f * cell_m), 1.0f / cell_m, 1.0f / cell_m};
  t.stain_scale = 1.0f / (4.0f * cell_m);
  // Two patterns from one seed: the stains must not follow the streaks' lattice values.
  t.streak_seed = texMix(texture.seed ^ 0x3C6EF372u);
  t.stain_seed = texMix(texture.seed ^ 0xA54FF53Au);
  return t;
}

float textureFactor(const Eigen::Vector3f& world, const TextureTerms& t) {
  const float streak = 2.0f * texNoise(world.cwiseProduct(t.streak_scale), t.streak_seed) - 1.0f;
  const float m = texNoise(world * t.stain_scale, t.stain_seed);
  // Only where the low-frequency noise is high is there a stain: above 0.7, some 15 % of the
  // surface (value noise gathers around 0.5).
  const float s = std::clamp((m - 0.7f) * 6.6666667f, 0.0f, 1.0f);
  const float stain = s * s * (3.0f - 2.0f * s);
  return (1.0f + t.grain * streak) * (1.0f - t.stains * stain);
}

}  // namespace reach::render
