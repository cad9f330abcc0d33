#include "cpu_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace reach::render {
namespace {

// As the OpenGL renderer: grey where nothing is hit, a light from above and slightly aside,
// ambient 0.35 (shaded_program.cc).
constexpr float kBackground = 0.6f;
constexpr float kAmbient = 0.35f;

struct Vertex {
  Eigen::Vector3d cam;     // OpenCV camera axes
  Eigen::Vector3f normal;  // world, not yet normalised (as the shader's varying)
};

// The frame being drawn.
struct Target {
  int width = 0, height = 0;
  Intrinsics k;
  double near_plane = 0.0, far_plane = 0.0;
  std::uint8_t* rgb = nullptr;
  float* depth = nullptr;  // camera Z per pixel; +inf where nothing is drawn yet
  Eigen::Vector3f light;
};

// Round to nearest, as GL's conversion to 8-bit unsigned normalised colour.
std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

// Twice the signed area of (a, b, p): which side of a->b the point p lies on.
double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// A pixel centre exactly on an edge shared by two triangles belongs to one of them only (the
// top-left rule; with positive area in image axes, v down).
bool ownsTies(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  return d.y() < 0 || (d.y() == 0 && d.x() > 0);
}

void rasterise(Target& t, std::array<Vertex, 3> v, const Eigen::Vector3f& colour) {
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
  const Eigen::Vector2d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]);
  const Eigen::Vector2d hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
  // Pixel (c, r) has its centre at (c + 0.5, r + 0.5).
  const int c0 = std::max(0, static_cast<int>(std::ceil(lo.x() - 0.5)));
  const int c1 = std::min(t.width - 1, static_cast<int>(std::floor(hi.x() - 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::ceil(lo.y() - 0.5)));
  const int r1 = std::min(t.height - 1, static_cast<int>(std::floor(hi.y() - 0.5)));
  if (c0 > c1 || r0 > r1) return;
  const std::array<bool, 3> ties = {ownsTies(p[1], p[2]), ownsTies(p[2], p[0]),
                                    ownsTies(p[0], p[1])};
  const std::array<double, 3> inv_z = {1.0 / v[0].cam.z(), 1.0 / v[1].cam.z(), 1.0 / v[2].cam.z()};
  // The edge functions are affine in the pixel centre: one step per column, so each row's
  // covered span follows from where each of them changes sign.
  std::array<double, 3> step;
  for (int i = 0; i < 3; ++i) step[i] = -(p[(i + 2) % 3].y() - p[(i + 1) % 3].y());
  const double inv_area = 1.0 / area;
  for (int r = r0; r <= r1; ++r) {
    const Eigen::Vector2d q(c0 + 0.5, r + 0.5);
    std::array<double, 3> w = {edge(p[1], p[2], q), edge(p[2], p[0], q), edge(p[0], p[1], q)};
    double lo_c = c0, hi_c = c1;
    for (int i = 0; i < 3; ++i) {
      if (step[i] > 0) lo_c = std::max(lo_c, c0 + std::floor(-w[i] / step[i]));
      if (step[i] < 0) hi_c = std::min(hi_c, c0 + std::ceil(-w[i] / step[i]));
      if (step[i] == 0 && w[i] < 0) hi_c = lo_c - 1;
    }
    if (lo_c > hi_c) continue;
    const int first = static_cast<int>(lo_c);
    for (int i = 0; i < 3; ++i) w[i] += step[i] * (first - c0);
    for (int c = first; c <= static_cast<int>(hi_c);
         ++c, w[0] += step[0], w[1] += step[1], w[2] += step[2]) {
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) inside = w[i] > 0 || (w[i] == 0 && ties[i]);
      if (!inside) continue;
      // Barycentrics in the image, then perspective-correct: 1/Z is affine on screen.
      const std::array<double, 3> b = {w[0] * inv_area * inv_z[0], w[1] * inv_area * inv_z[1],
                                       w[2] * inv_area * inv_z[2]};
      const double z = 1.0 / (b[0] + b[1] + b[2]);
      const std::size_t idx = static_cast<std::size_t>(r) * t.width + c;
      if (z < t.near_plane || z > t.far_plane || z >= t.depth[idx]) continue;
      const Eigen::Vector3f n = static_cast<float>(b[0] * z) * v[0].normal +
                                static_cast<float>(b[1] * z) * v[1].normal +
                                static_cast<float>(b[2] * z) * v[2].normal;
      const float lambert = std::max(n.normalized().dot(t.light), 0.0f);
      const Eigen::Vector3f rgb = colour * (kAmbient + (1.0f - kAmbient) * lambert);
      t.depth[idx] = static_cast<float>(z);
      for (int k = 0; k < 3; ++k) t.rgb[3 * idx + k] = toByte(rgb[k]);
    }
  }
}

// Clips a triangle to Z >= near (the part in front of the camera) and rasterises the rest.
void drawTriangle(Target& t, const std::array<Vertex, 3>& v, const Eigen::Vector3f& colour) {
  int in_front = 0;
  for (const auto& x : v) in_front += x.cam.z() >= t.near_plane;
  if (in_front == 3) return rasterise(t, v, colour);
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
      poly[n++] = {a.cam + s * (b.cam - a.cam),
                   a.normal + static_cast<float>(s) * (b.normal - a.normal)};
    }
  }
  for (int i = 1; i + 1 < n; ++i) rasterise(t, {poly[0], poly[i], poly[i + 1]}, colour);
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

CpuRenderer::CpuRenderer(const std::string& why_not_gl)
    : meshes_(buildUnitMeshes()),
      // Braces: clang 14 (the fuzz build) lacks C++20's parenthesised aggregate init.
      box_{meshes_.box, vertexSpan(meshes_.box)},
      cylinder_{meshes_.cylinder, vertexSpan(meshes_.cylinder)},
      sphere_{meshes_.sphere, vertexSpan(meshes_.sphere)},
      description_(why_not_gl.empty() ? "cpu rasteriser"
                                      : "cpu rasteriser (no OpenGL: " + why_not_gl + ")") {}

void CpuRenderer::renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                             bool with_depth, Image& out) {
  validateCamera(camera);
  const auto pixels = static_cast<std::size_t>(camera.width) * camera.height;
  out.width = camera.width;
  out.height = camera.height;
  out.rgb.assign(3 * pixels, toByte(kBackground));
  // The depth buffer is the caller's when it asked for depth, else this thread's.
  thread_local std::vector<float> scratch;
  std::vector<float>& depth = with_depth ? out.depth : scratch;
  depth.assign(pixels, std::numeric_limits<float>::infinity());
  if (!with_depth) out.depth.clear();

  Target t;
  t.width = camera.width;
  t.height = camera.height;
  t.k = intrinsicsFor(camera);
  t.near_plane = camera.near_plane;
  t.far_plane = camera.far_plane;
  t.rgb = out.rgb.data();
  t.depth = depth.data();
  t.light = Eigen::Vector3f(0.25f, 0.15f, 1.0f).normalized();
  const Eigen::Isometry3d cam_from_world = worldFromCamera(camera).inverse();

  // One unit mesh placed and scaled; normals go with R S^-1, as in the shader.
  const auto drawMesh = [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale,
                            const Mesh& m, const Eigen::Vector4f& rgba) {
    const MeshRange& mesh = m.range;
    if ((scale.array() <= 0.0).any()) return;  // degenerate shapes cover no pixels
    const Eigen::Isometry3d cam_from_model = cam_from_world * pose;
    const Eigen::Matrix3f normal_matrix =
        (pose.linear() * scale.cwiseInverse().asDiagonal()).cast<float>();
    const Eigen::Vector3f colour = rgba.head<3>();
    // Every vertex of the mesh once (its triangles share them), then its triangles.
    thread_local std::vector<Vertex> placed;
    const auto [first, count] = m.vertices;
    placed.resize(count);
    for (std::uint32_t k = 0; k < count; ++k) {
      const float* data = &meshes_.vertices[6 * (first + k)];
      const Eigen::Vector3d local(data[0] * scale.x(), data[1] * scale.y(), data[2] * scale.z());
      placed[k] = {cam_from_model * local,
                   normal_matrix * Eigen::Vector3f(data[3], data[4], data[5])};
    }
    for (std::uint32_t i = 0; i < mesh.index_count; i += 3) {
      std::array<Vertex, 3> v;
      for (int k = 0; k < 3; ++k) v[k] = placed[meshes_.indices[mesh.first_index + i + k] - first];
      // Back faces: counter-clockwise seen from outside, so a face turned away has its
      // winding's normal pointing away from the camera.
      const Eigen::Vector3d face = (v[1].cam - v[0].cam).cross(v[2].cam - v[0].cam);
      if (face.dot(v[0].cam) >= 0) continue;
      drawTriangle(t, v, colour);
    }
  };
  using Type = sim::Shape::Type;
  for (const auto& s : shapes) {
    const Eigen::Vector3d& size = s.shape.size;
    switch (s.shape.type) {
      case Type::kBox:
        drawMesh(s.pose, size, box_, s.shape.rgba);
        break;
      case Type::kCylinder:
        drawMesh(s.pose, {size.x(), size.x(), size.y()}, cylinder_, s.shape.rgba);
        break;
      case Type::kSphere:
        drawMesh(s.pose, Eigen::Vector3d::Constant(size.x()), sphere_, s.shape.rgba);
        break;
      case Type::kCapsule: {
        const double r = size.x(), half = 0.5 * size.y();
        drawMesh(s.pose, {r, r, size.y()}, cylinder_, s.shape.rgba);
        for (double end : {half, -half}) {
          drawMesh(s.pose * Eigen::Translation3d(0, 0, end), Eigen::Vector3d::Constant(r), sphere_,
                   s.shape.rgba);
        }
        break;
      }
    }
  }
}

}  // namespace reach::render
