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
#include "reach/common/camera.h"
#include "reach/render/image.h"
#include "reach/sim/geometry.h"
#include "shaded_program.h"
#include "unit_meshes.h"

namespace reach::render {

class GlSceneRenderer {
 public:
  GlSceneRenderer();
  ~GlSceneRenderer();
  GlSceneRenderer(const GlSceneRenderer&) = delete;
  GlSceneRenderer& operator=(const GlSceneRenderer&) = delete;

  // camera must already be validated. Throws std::runtime_error on a GL error.
  void render(std::span<const sim::PosedShape> shapes, const CameraParams& camera, bool with_depth,
              Image& out);
  std::string rendererString() const;

 private:
  void drawShape(const Eigen::Matrix4d& clip_from_world, const sim::PosedShape& s) const;
  void drawMesh(const Eigen::Matrix4d& clip_from_world, const Eigen::Isometry3d& pose,
                const Eigen::Vector3d& scale, const MeshRange& mesh,
                const Eigen::Vector4f& rgba) const;
  void readColor(int width, int height, Image& out);
  void readDepth(const CameraParams& camera, Image& out);

  ShadedProgram program_;
  Framebuffer framebuffer_;
  GLuint vao_ = 0, vbo_ = 0, ibo_ = 0;
  MeshRange box_, cylinder_, sphere_;
  std::vector<std::uint8_t> rgba_scratch_;  // reused across frames
  std::vector<float> depth_scratch_;
};

}  // namespace reach::render
