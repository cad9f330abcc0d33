#pragma once
// The scene drawn on the CPU: the same unit meshes, camera and shading as the OpenGL renderer
// (gl_scene_renderer.cc, shaded_program.cc), rasterised at pixel centres with a depth buffer,
// back faces culled and normals interpolated with perspective correction. For machines
// without EGL (and images without Mesa's LLVM): a 120 x 120 frame of the scene's few thousand
// triangles takes about as long as llvmpipe. Thread-safe: any number of threads may render at
// once (each draws into its own buffers).
#include <string>
#include <utility>

#include "reach/render/renderer.h"
#include "shadow_map.h"
#include "unit_meshes.h"

namespace reach::render {

class CpuRenderer final : public Renderer {
 public:
  // why_not_gl: why OpenGL was not used (empty: the CPU was asked for), for description().
  explicit CpuRenderer(const std::string& why_not_gl);
  using Renderer::renderInto;
  void renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                  const sim::Lighting& lighting, bool with_depth, Image& out) override;
  std::string description() const override { return description_; }

 private:
  // A unit mesh's triangles and the block of vertices they use (first, count).
  struct Mesh {
    MeshRange range;
    std::pair<std::uint32_t, std::uint32_t> vertices;
  };
  std::pair<std::uint32_t, std::uint32_t> vertexSpan(const MeshRange& mesh) const;
  const Mesh& mesh(UnitMesh m) const;
  void drawShadowMap(std::span<const sim::PosedShape> shapes, CpuShadowMap& map) const;

  UnitMeshes meshes_;
  Mesh box_, cylinder_, sphere_;
  std::string description_;
};

}  // namespace reach::render
