#pragma once
// Draws posed primitives into the offscreen framebuffer and reads the frame back. Every call,
// including construction and destruction, must happen on the thread where the GL context is
// current.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <string>
#include <vector>

#include "framebuffer.h"
#include "gl_shadow_pass.h"
#include "reach/common/camera.h"
#include "reach/render/image.h"
#include "reach/sim/geometry.h"
#include "reach/sim/view_conditions.h"
#include "shaded_program.h"
#include "unit_meshes.h"

namespace reach::render {

class GlSceneRenderer {
 public:
  GlSceneRenderer();
  ~GlSceneRenderer();
  GlSceneRenderer(const GlSceneRenderer&) = delete;
  GlSceneRenderer& operator=(const GlSceneRenderer&) = delete;

  // camera and lighting must already be validated. Throws std::runtime_error on a GL error.
  void render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
              const sim::Lighting& lighting, bool with_depth, Image& out);
  std::string rendererString() const;

 private:
  void drawShadowMap(std::span<const sim::PosedShape> shapes, const LightCamera& light);
  void drawShape(const Eigen::Matrix4d& clip_from_world, const sim::PosedShape& s) const;
  void drawElements(UnitMesh mesh) const;
  void readColor(int width, int height, Image& out);
  void readDepth(const CameraParams& camera, Image& out);

  ShadedProgram program_;
  GlShadowPass shadow_pass_;
  Framebuffer framebuffer_;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  MeshRange box_, cylinder_, sphere_;
  std::vector<std::uint8_t> rgba_scratch_;  // reused across frames
  std::vector<float> depth_scratch_;
};

}  // namespace reach::render
