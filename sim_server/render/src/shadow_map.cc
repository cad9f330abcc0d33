#include "shadow_map.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "cpu_raster.h"
#include "unit_meshes.h"

namespace reach::render {
namespace {

// Steeper than this (about 84 degrees) the slope bias stops growing: grazing surfaces are
// nearly unlit anyway, and an unbounded bias would lift whole shadows off them.
constexpr float kMaxSlope = 10.0f;
// In texels of the map, converted to depth units by the fitted depth range.
constexpr double kBiasConstantTexels = 0.5;
constexpr double kBiasSlopeTexels = 1.0;

// Half extents of a unit mesh scaled by scale, in its own axes.
Eigen::Vector3d halfExtents(UnitMesh mesh, const Eigen::Vector3d& scale) {
  switch (mesh) {
    case UnitMesh::kBox:
      return 0.5 * scale;
    case UnitMesh::kCylinder:
      return {scale.x(), scale.y(), 0.5 * scale.z()};
    case UnitMesh::kSphere:
      break;
  }
  return scale;
}

}  // namespace

int shadowMapSide(int width, int height) {
  const auto want = static_cast<unsigned>(std::max(width, height));
  return static_cast<int>(std::clamp(std::bit_ceil(want), 128u, 1024u));
}

LightCamera fitLightCamera(std::span<const sim::PosedShape> shapes, const Eigen::Vector3f& to_light,
                           int side) {
  LightCamera cam;
  // Light axes: z towards the light, x and y across its beam.
  const Eigen::Vector3d z = to_light.cast<double>().normalized();
  const Eigen::Vector3d hint =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = hint.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d light_from_world;
  light_from_world << x.transpose(), y.transpose(), z.transpose();

  Eigen::AlignedBox3d box;
  for (const auto& s : shapes) {
    forEachUnitMesh(
        s, [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale, UnitMesh mesh) {
          const Eigen::Vector3d half = pose.linear().cwiseAbs() * halfExtents(mesh, scale);
          box.extend(pose.translation() - half);
          box.extend(pose.translation() + half);
        });
  }
  if (box.isEmpty() || !box.min().allFinite() || !box.max().allFinite()) return cam;
  Eigen::AlignedBox3d in_light;
  for (int k = 0; k < 8; ++k) {
    in_light.extend(light_from_world * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  // A margin so that nothing drawn touches the clip planes.
  const Eigen::Vector3d pad = (0.01 * in_light.sizes()).array() + 1e-3;
  const Eigen::Vector3d lo = in_light.min() - pad, hi = in_light.max() + pad;
  const Eigen::Vector3d extent = hi - lo;

  // window = ((lx - lo.x) / extent.x * side, (ly - lo.y) / extent.y * side,
  //           (hi.z - lz) / extent.z): nearest the light at depth 0.
  Eigen::Matrix4d window = Eigen::Matrix4d::Identity();
  window.block<1, 3>(0, 0) = (side / extent.x()) * x.transpose();
  window(0, 3) = -side * lo.x() / extent.x();
  window.block<1, 3>(1, 0) = (side / extent.y()) * y.transpose();
  window(1, 3) = -side * lo.y() / extent.y();
  window.block<1, 3>(2, 0) = (-1.0 / extent.z()) * z.transpose();
  window(2, 3) = hi.z() / extent.z();
  // GL: window = (ndc + 1) / 2 * (side, side, 1), so ndc = window * 2 / (side, side, 1) - 1.
  Eigen::Matrix4d ndc_from_window = Eigen::Matrix4d::Identity();
  ndc_from_window.diagonal() << 2.0 / side, 2.0 / side, 2.0, 1.0;
  ndc_from_window.block<3, 1>(0, 3).setConstant(-1.0);

  cam.side = side;
  cam.window_from_world = window;
  cam.clip_from_world = ndc_from_window * window;
  const double texel = std::max(extent.x(), extent.y()) / side;
  cam.bias_constant = static_cast<float>(kBiasConstantTexels * texel / extent.z());
  cam.bias_slope = static_cast<float>(kBiasSlopeTexels * texel / extent.z());
  return cam;
}

void CpuShadowMap::reset(const LightCamera& camera) {
  camera_ = camera;
  window_from_world_ = camera.window_from_world.cast<float>();
  depth_.assign(static_cast<std::size_t>(camera.side) * camera.side, 1.0f);
}

void CpuShadowMap::drawTriangle(const std::array<Eigen::Vector3d, 3>& window) {
  const int side = camera_.side;
  // Image axes (v down) for the coverage walk; row r there is GL row side - 1 - r.
  std::array<Eigen::Vector2d, 3> p;
  for (int i = 0; i < 3; ++i) p[i] = {window[i].x(), side - window[i].y()};
  // Counter-clockwise in GL's y-up window is clockwise here: those face the light, culled.
  const double area = edge(p[0], p[1], p[2]);
  if (area <= 0.0) return;
  const double inv_area = 1.0 / area;
  forEachCoveredPixel(p, side, side, [&](int r, int c, const std::array<double, 3>& w) {
    const auto d = static_cast<float>(
        (w[0] * window[0].z() + w[1] * window[1].z() + w[2] * window[2].z()) * inv_area);
    float& texel = depth_[static_cast<std::size_t>(side - 1 - r) * side + c];
    texel = std::min(texel, d);
  });
}

// Keep in step with kShadowLookupGlsl.
float CpuShadowMap::lit(const Eigen::Vector3f& world, float cos_to_light) const {
  const Eigen::Vector4f q = window_from_world_ * world.homogeneous();
  const float slope = std::min(
      std::sqrt(std::max(1.0f - cos_to_light * cos_to_light, 0.0f)) / cos_to_light, kMaxSlope);
  const float d = q.z() - (camera_.bias_constant + camera_.bias_slope * slope);
  const float tx = q.x() - 0.5f, ty = q.y() - 0.5f;
  const float ix = std::floor(tx), iy = std::floor(ty);
  const float fx = tx - ix, fy = ty - iy;
  const int hi = camera_.side - 1;
  const int x0 = std::clamp(static_cast<int>(ix), 0, hi),
            x1 = std::clamp(static_cast<int>(ix) + 1, 0, hi);
  const int y0 = std::clamp(static_cast<int>(iy), 0, hi),
            y1 = std::clamp(static_cast<int>(iy) + 1, 0, hi);
  const auto tap = [&](int x, int y) {
    return d <= depth_[static_cast<std::size_t>(y) * camera_.side + x] ? 1.0f : 0.0f;
  };
  const float a = tap(x0, y0), b = tap(x1, y0), c = tap(x0, y1), e = tap(x1, y1);
  // Exact 1 and 0 away from edges: a lit pixel must shade exactly as without shadows.
  const float n = a + b + c + e;
  if (n == 4.0f) return 1.0f;
  if (n == 0.0f) return 0.0f;
  const float bottom = a + (b - a) * fx, top = c + (e - c) * fx;
  return bottom + (top - bottom) * fy;
}

const char* const kShadowLookupGlsl = R"(
uniform sampler2D u_shadow_map;
uniform mat4 u_shadow_from_world;
uniform int u_shadow_side;
uniform vec2 u_shadow_bias;

float shadowTap(int x, int y, float d) {
  return d <= texelFetch(u_shadow_map, ivec2(x, y), 0).r ? 1.0 : 0.0;
}

float shadowLit(vec3 world, float cos_to_light) {
  vec4 q = u_shadow_from_world * vec4(world, 1.0);
  float slope = min(sqrt(max(1.0 - cos_to_light * cos_to_light, 0.0)) / cos_to_light,
                    10.0);  // kMaxSlope
  float d = q.z - (u_shadow_bias.x + u_shadow_bias.y * slope);
  vec2 t = q.xy - 0.5;
  vec2 i = floor(t);
  vec2 f = t - i;
  int hi = u_shadow_side - 1;
  int x0 = clamp(int(i.x), 0, hi), x1 = clamp(int(i.x) + 1, 0, hi);
  int y0 = clamp(int(i.y), 0, hi), y1 = clamp(int(i.y) + 1, 0, hi);
  float a = shadowTap(x0, y0, d), b = shadowTap(x1, y0, d);
  float c = shadowTap(x0, y1, d), e = shadowTap(x1, y1, d);
  float n = a + b + c + e;
  if (n == 4.0) return 1.0;
  if (n == 0.0) return 0.0;
  float bottom = a + (b - a) * f.x, top = c + (e - c) * f.x;
  return bottom + (top - bottom) * f.y;
}
)";

}  // namespace reach::render
