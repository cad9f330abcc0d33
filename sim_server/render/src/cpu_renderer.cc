#include "cpu_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "cpu_raster.h"
#include "light_terms.h"
#include "shadow_map.h"
#include "surface_texture.h"

namespace reach::render {
namespace {

struct Vertex {
  Eigen::Vector3d cam;     // OpenCV camera axes
  Eigen::Vector3f normal;  // world, not yet normalised (as the shader's varying)
  Eigen::Vector3f world;   // only where the frame needs it (Target::needs_world)
};

// The frame being drawn.
struct Target {
  int width = 0, height = 0;
  Intrinsics k;
  double near_plane = 0.0, far_plane = 0.0;
  std::uint8_t* rgb = nullptr;
  float* depth = nullptr;  // camera Z per pixel; +inf where nothing is drawn yet
  const LightTerms* light = nullptr;
  Eigen::Vector3f eye;
  const CpuShadowMap* shadow = nullptr;  // null: no shadows
  // Specular, shadows or a texture: the pixel's world position is interpolated too.
  bool needs_world = false;
};

// The shape being drawn.
struct Surface {
  Eigen::Vector3f albedo;
  Eigen::Vector3f base;                   // albedo times the light's colour
  const TextureTerms* texture = nullptr;  // null: the plain colour
};

// Round to nearest, as GL's conversion to 8-bit unsigned normalised colour.
std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

// view_conditions.h's formula as shaded_program.cc's fragment shader computes it: keep the
// two in step, down to the order of the operations (the default light must give the bytes the
// fixed light gave).
Eigen::Vector3f shade(const Target& t, const Surface& surface, const Eigen::Vector3f& normal,
                      const Eigen::Vector3f& world) {
  const LightTerms& light = *t.light;
  const Eigen::Vector3f n = normal.normalized();
  const float lambert = std::max(n.dot(light.to_light), 0.0f);
  float s = 1.0f;
  if (t.shadow != nullptr && lambert > 0.0f) s = t.shadow->lit(world, lambert);
  Eigen::Vector3f base = surface.base;
  if (surface.texture != nullptr) {
    base = (surface.albedo * textureFactor(world, *surface.texture)).cwiseProduct(light.colour);
  }
  Eigen::Vector3f rgb = base * (light.ambient + light.diffuse * (lambert * s));
  if (light.wants_specular && lambert > 0.0f) {
    const Eigen::Vector3f h = (light.to_light + (t.eye - world).normalized()).normalized();
    rgb += light.specular * (std::pow(std::max(n.dot(h), 0.0f), light.shininess) * s);
  }
  return rgb;
}

void rasterise(Target& t, std::array<Vertex, 3> v, const Surface& surface) {
  std::array<Eigen::Vector2d, 3> p;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& c = v[i].cam;
    p[i] = {t.k.fx * c.x() / c.z() + t.k.cx, t.k.fy * c.y() / c.z() + t.k.cy};
  }
  double area = edge(p[0], p[1], p[2]);
  if (area == 0.0) return;
  if (area < 0) {
    std::swap(p[1], p[2]);
    std::swap(v[1], v[2]);
    area = -area;
  }
  const std::array<double, 3> inv_z = {1.0 / v[0].cam.z(), 1.0 / v[1].cam.z(), 1.0 / v[2].cam.z()};
  const double inv_area = 1.0 / area;
  forEachCoveredPixel(p, t.width, t.height, [&](int r, int c, const std::array<double, 3>& w) {
    // Barycentrics in the image, then perspective-correct: 1/Z is affine on screen.
    const std::array<double, 3> b = {w[0] * inv_area * inv_z[0], w[1] * inv_area * inv_z[1],
                                     w[2] * inv_area * inv_z[2]};
    const double z = 1.0 / (b[0] + b[1] + b[2]);
    const std::size_t idx = static_cast<std::size_t>(r) * t.width + c;
    if (z < t.near_plane || z > t.far_plane || z >= t.depth[idx]) return;
    const std::array<float, 3> bz = {static_cast<float>(b[0] * z), static_cast<float>(b[1] * z),
                                     static_cast<float>(b[2] * z)};
    const Eigen::Vector3f n = bz[0] * v[0].normal + bz[1] * v[1].normal + bz[2] * v[2].normal;
    Eigen::Vector3f world = Eigen::Vector3f::Zero();
    if (t.needs_world) world = bz[0] * v[0].world + bz[1] * v[1].world + bz[2] * v[2].world;
    const Eigen::Vector3f rgb = shade(t, surface, n, world);
    t.depth[idx] = static_cast<float>(z);
    for (int k = 0; k < 3; ++k) t.rgb[3 * idx + k] = toByte(rgb[k]);
  });
}

// Clips a triangle to Z >= near (the part in front of the camera) and rasterises the rest.
void drawTriangle(Target& t, const std::array<Vertex, 3>& v, const Surface& surface) {
  int in_front = 0;
  for (const auto& x : v) in_front += x.cam.z() >= t.near_plane;
  if (in_front == 3) return rasterise(t, v, surface);
  if (in_front == 0) return;
  std::array<Vertex, 4> poly;
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Vertex& a = v[i];
    const Vertex& b = v[(i + 1) % 3];
    const bool a_in = a.cam.z() >= t.near_plane, b_in = b.cam.z() >= t.near_plane;
    if (a_in) poly[n++] = a;
    if (a_in != b_in) {
      const double s = (t.near_plane - a.cam.z()) / (b.cam.z() - a.cam.z());
      const auto sf = static_cast<float>(s);
      poly[n++] = {a.cam + s * (b.cam - a.cam), a.normal + sf * (b.normal - a.normal),
                   a.world + sf * (b.world - a.world)};
    }
  }
  for (int i = 1; i + 1 < n; ++i) rasterise(t, {poly[0], poly[i], poly[i + 1]}, surface);
}

}  // namespace

// The vertices a mesh's triangles use: a contiguous block, as buildUnitMeshes adds them.
std::pair<std::uint32_t, std::uint32_t> CpuRenderer::vertexSpan(const MeshRange& mesh) const {
  std::uint32_t lo = ~0u, hi = 0;
  for (std::uint32_t i = 0; i < mesh.index_count; ++i) {
    lo = std::min(lo, meshes_.indices[mesh.first_index + i]);
    hi = std::max(hi, meshes_.indices[mesh.first_index + i]);
  }
  return {lo, hi - lo + 1};
}

const CpuRenderer::Mesh& CpuRenderer::mesh(UnitMesh m) const {
  return m == UnitMesh::kBox ? box_ : m == UnitMesh::kCylinder ? cylinder_ : sphere_;
}

CpuRenderer::CpuRenderer(const std::string& why_not_gl)
    : meshes_(buildUnitMeshes()),
      // Braces: clang 14 (the fuzz build) lacks C++20's parenthesised aggregate init.
      box_{meshes_.box, vertexSpan(meshes_.box)},
      cylinder_{meshes_.cylinder, vertexSpan(meshes_.cylinder)},
      sphere_{meshes_.sphere, vertexSpan(meshes_.sphere)},
      description_(why_not_gl.empty() ? "cpu rasteriser"
                                      : "cpu rasteriser (no OpenGL: " + why_not_gl + ")") {}

void CpuRenderer::drawShadowMap(std::span<const sim::PosedShape> shapes, CpuShadowMap& map) const {
  thread_local std::vector<Eigen::Vector3d> placed;
  for (const auto& s : shapes) {
    forEachUnitMesh(s, [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale,
                           UnitMesh kind) {
      const Mesh& m = mesh(kind);
      Eigen::Matrix4d model = pose.matrix();
      model.block<3, 3>(0, 0) *= scale.asDiagonal();
      const Eigen::Matrix4d window_from_model = map.camera().window_from_world * model;
      const auto [first, count] = m.vertices;
      placed.resize(count);
      for (std::uint32_t k = 0; k < count; ++k) {
        const float* data = &meshes_.vertices[6 * (first + k)];
        placed[k] = (window_from_model * Eigen::Vector4d(data[0], data[1], data[2], 1.0)).head<3>();
      }
      for (std::uint32_t i = 0; i < m.range.index_count; i += 3) {
        const std::uint32_t* tri = &meshes_.indices[m.range.first_index + i];
        map.drawTriangle({placed[tri[0] - first], placed[tri[1] - first], placed[tri[2] - first]});
      }
    });
  }
}

void CpuRenderer::renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                             const sim::Lighting& lighting, bool with_depth, Image& out) {
  validateCamera(camera);
  validateLighting(lighting);
  const auto pixels = static_cast<std::size_t>(camera.width) * camera.height;
  out.width = camera.width;
  out.height = camera.height;
  const std::array<std::uint8_t, 3> bg = {toByte(lighting.background.x()),
                                          toByte(lighting.background.y()),
                                          toByte(lighting.background.z())};
  if (bg[0] == bg[1] && bg[1] == bg[2]) {
    out.rgb.assign(3 * pixels, bg[0]);
  } else {
    out.rgb.resize(3 * pixels);
    for (std::size_t p = 0; p < pixels; ++p) std::copy(bg.begin(), bg.end(), &out.rgb[3 * p]);
  }
  // The depth buffer is the caller's when it asked for depth, else this thread's.
  thread_local std::vector<float> scratch;
  std::vector<float>& depth = with_depth ? out.depth : scratch;
  depth.assign(pixels, std::numeric_limits<float>::infinity());
  if (!with_depth) out.depth.clear();

  const LightTerms light = lightTerms(lighting);
  Target t;
  t.width = camera.width;
  t.height = camera.height;
  t.k = intrinsicsFor(camera);
  t.near_plane = camera.near_plane;
  t.far_plane = camera.far_plane;
  t.rgb = out.rgb.data();
  t.depth = depth.data();
  t.light = &light;
  t.eye = camera.eye.cast<float>();
  // Each thread its own map: any number of threads render at once.
  thread_local CpuShadowMap shadow_map;
  if (lighting.shadows) {
    const LightCamera light_camera =
        fitLightCamera(shapes, light.to_light, shadowMapSide(camera.width, camera.height));
    if (light_camera.side > 0) {
      shadow_map.reset(light_camera);
      drawShadowMap(shapes, shadow_map);
      t.shadow = &shadow_map;
    }
  }
  t.needs_world = t.shadow != nullptr || light.wants_specular ||
                  std::any_of(shapes.begin(), shapes.end(),
                              [](const sim::PosedShape& s) { return s.shape.texture.any(); });
  const Eigen::Isometry3d cam_from_world = worldFromCamera(camera).inverse();

  for (const auto& s : shapes) {
    const TextureTerms texture = textureTerms(s.shape.texture);
    Surface surface;
    surface.albedo = s.shape.rgba.head<3>();
    surface.base = surface.albedo.cwiseProduct(light.colour);
    surface.texture = s.shape.texture.any() ? &texture : nullptr;
    // One unit mesh placed and scaled; normals go with R S^-1, as in the shader.
    forEachUnitMesh(s, [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale,
                           UnitMesh kind) {
      const Mesh& m = mesh(kind);
      const Eigen::Isometry3d cam_from_model = cam_from_world * pose;
      const Eigen::Matrix3f normal_matrix =
          (pose.linear() * scale.cwiseInverse().asDiagonal()).cast<float>();
      // Every vertex of the mesh once (its triangles share them), then its triangles.
      thread_local std::vector<Vertex> placed;
      const auto [first, count] = m.vertices;
      placed.resize(count);
      for (std::uint32_t k = 0; k < count; ++k) {
        const float* data = &meshes_.vertices[6 * (first + k)];
        const Eigen::Vector3d local(data[0] * scale.x(), data[1] * scale.y(), data[2] * scale.z());
        placed[k].cam = cam_from_model * local;
        placed[k].normal = normal_matrix * Eigen::Vector3f(data[3], data[4], data[5]);
        if (t.needs_world) placed[k].world = (pose * local).cast<float>();
      }
      for (std::uint32_t i = 0; i < m.range.index_count; i += 3) {
        std::array<Vertex, 3> v;
        for (int k = 0; k < 3; ++k) {
          v[k] = placed[meshes_.indices[m.range.first_index + i + k] - first];
        }
        // Back faces: counter-clockwise seen from outside, so a face turned away has its
        // winding's normal pointing away from the camera.
        const Eigen::Vector3d face = (v[1].cam - v[0].cam).cross(v[2].cam - v[0].cam);
        if (face.dot(v[0].cam) >= 0) continue;
        drawTriangle(t, v, surface);
      }
    });
  }
}

}  // namespace reach::render
