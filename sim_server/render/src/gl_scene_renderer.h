#pragma once
// Draws posed primitives into the offscreen framebuffer and reads the frame back. Every call,
// including construction and destruction, must happen on the thread where the GL context is
// current.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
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
  // The frame's light and shadow, set on each program variant the first time it is used.
  struct FrameState {
    const LightTerms* light = nullptr;
    Eigen::Vector3f eye = Eigen::Vector3f::Zero();
    const LightCamera* shadow = nullptr;
    std::array<bool, 8> set{};
    int current = -1;
  };
  // The variant with these features, compiled on first use.
  ShadedProgram& program(const ShadingFeatures& features);
  void drawShape(const Eigen::Matrix4d& clip_from_world, const sim::PosedShape& s,
                 FrameState& frame);
  void drawElements(UnitMesh mesh) const;
  void readColor(int width, int height, Image& out);
  void readDepth(const CameraParams& camera, Image& out);

  std::array<std::unique_ptr<ShadedProgram>, 8> programs_;
  GlShadowPass shadow_pass_;
  Framebuffer framebuffer_;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  MeshRange box_, cylinder_, sphere_;
  std::vector<std::uint8_t> rgba_scratch_;  // reused across frames
  std::vector<float> depth_scratch_;
};

}  // namespace reach::render
