#include "gl_scene_renderer.h"

#include <algorithm>
#include <stdexcept>

#include "gl_projection.h"

namespace reach::render {
namespace {

void checkGl(const char* where) {
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    throw std::runtime_error(std::string("GL error ") + std::to_string(err) + " in " + where);
  }
}

}  // namespace

GlSceneRenderer::GlSceneRenderer() {
  const UnitMeshes meshes = buildUnitMeshes();
  box_ = meshes.box;
  cylinder_ = meshes.cylinder;
  sphere_ = meshes.sphere;
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(meshes.vertices.size() * sizeof(float)),
               meshes.vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(meshes.indices.size() * sizeof(std::uint32_t)),
               meshes.indices.data(), GL_STATIC_DRAW);
  constexpr GLsizei kStride = 6 * sizeof(float);
  glEnableVertexAttribArray(ShadedProgram::kPositionAttrib);
  glVertexAttribPointer(ShadedProgram::kPositionAttrib, 3, GL_FLOAT, GL_FALSE, kStride, nullptr);
  glEnableVertexAttribArray(ShadedProgram::kNormalAttrib);
  glVertexAttribPointer(ShadedProgram::kNormalAttrib, 3, GL_FLOAT, GL_FALSE, kStride,
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  // The fixed look's variant now, so that a driver that cannot compile it fails here (and
  // the server falls back to the CPU) rather than at the first frame.
  program({});
  checkGl("setup");
}

GlSceneRenderer::~GlSceneRenderer() {
  glDeleteBuffers(1, &ibo_);
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

std::string GlSceneRenderer::rendererString() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s != nullptr ? s : "unknown";
}

void GlSceneRenderer::render(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                             const sim::Lighting& lighting, bool with_depth, Image& out) {
  const LightTerms light = lightTerms(lighting);
  LightCamera shadow;
  if (lighting.shadows) {
    shadow = fitLightCamera(shapes, light.to_light, shadowMapSide(camera.width, camera.height));
    if (shadow.side > 0) drawShadowMap(shapes, shadow);
  }
  const Eigen::Matrix4d clip_from_world =
      glProjection(intrinsicsFor(camera), camera.width, camera.height, camera.near_plane,
                   camera.far_plane) *
      glView(worldFromCamera(camera));
  framebuffer_.bind(camera.width, camera.height);
  glViewport(0, 0, camera.width, camera.height);
  const Eigen::Vector3f& bg = lighting.background;
  glClearColor(bg.x(), bg.y(), bg.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  FrameState frame;
  frame.light = &light;
  frame.eye = camera.eye.cast<float>();
  frame.shadow = shadow.side > 0 ? &shadow : nullptr;
  glBindVertexArray(vao_);
  for (const auto& s : shapes) drawShape(clip_from_world, s, frame);
  readColor(camera.width, camera.height, out);
  if (with_depth) {
    readDepth(camera, out);
  } else {
    out.depth.clear();
  }
  checkGl("render");
}

void GlSceneRenderer::drawShadowMap(std::span<const sim::PosedShape> shapes,
                                    const LightCamera& light) {
  shadow_pass_.begin(light);
  glBindVertexArray(vao_);
  for (const auto& s : shapes) {
    forEachUnitMesh(
        s, [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale, UnitMesh mesh) {
          Eigen::Matrix4d model = pose.matrix();
          model.block<3, 3>(0, 0) *= scale.asDiagonal();
          const Eigen::Matrix4f mvp = (light.clip_from_world * model).cast<float>();
          shadow_pass_.setMvp(mvp.data());
          drawElements(mesh);
        });
  }
  shadow_pass_.end(ShadedProgram::kShadowUnit);
}

ShadedProgram& GlSceneRenderer::program(const ShadingFeatures& features) {
  auto& p = programs_[features.index()];
  if (!p) p = std::make_unique<ShadedProgram>(features);
  return *p;
}

void GlSceneRenderer::drawShape(const Eigen::Matrix4d& clip_from_world, const sim::PosedShape& s,
                                FrameState& frame) {
  const TextureTerms texture = textureTerms(s.shape.texture);
  const TextureTerms* textured = s.shape.texture.any() ? &texture : nullptr;
  const ShadingFeatures features{frame.shadow != nullptr, textured != nullptr,
                                 frame.light->wants_specular};
  ShadedProgram& shaded = program(features);
  const int variant = features.index();
  if (frame.current != variant) {
    shaded.use();
    frame.current = variant;
  }
  if (!frame.set[variant]) {
    shaded.setFrame(*frame.light, frame.eye, frame.shadow);
    frame.set[variant] = true;
  }
  forEachUnitMesh(
      s, [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale, UnitMesh mesh) {
        Eigen::Matrix4d model = pose.matrix();
        model.block<3, 3>(0, 0) *= scale.asDiagonal();
        const Eigen::Matrix4f mvp = (clip_from_world * model).cast<float>();
        const Eigen::Matrix4f world = model.cast<float>();
        // Normals transform with the inverse transpose of R * S, i.e. R * S^-1.
        const Eigen::Matrix3f normal =
            (pose.linear() * scale.cwiseInverse().asDiagonal()).cast<float>();
        shaded.setShape(mvp.data(), world.data(), normal.data(), s.shape.rgba.data(), textured);
        drawElements(mesh);
      });
}

void GlSceneRenderer::drawElements(UnitMesh mesh) const {
  const MeshRange& range = mesh == UnitMesh::kBox        ? box_
                           : mesh == UnitMesh::kCylinder ? cylinder_
                                                         : sphere_;
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(range.index_count), GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(range.first_index * sizeof(std::uint32_t)));
}

void GlSceneRenderer::readColor(int width, int height, Image& out) {
  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  rgba_scratch_.resize(w * h * 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_scratch_.data());
  out.width = width;
  out.height = height;
  out.rgb.resize(w * h * 3);
  // GL's first row is the bottom one.
  for (std::size_t row = 0; row < h; ++row) {
    const std::uint8_t* src = rgba_scratch_.data() + (h - 1 - row) * w * 4;
    std::uint8_t* dst = out.rgb.data() + row * w * 3;
    for (std::size_t col = 0; col < w; ++col, src += 4, dst += 3) {
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
    }
  }
}

void GlSceneRenderer::readDepth(const CameraParams& camera, Image& out) {
  const auto w = static_cast<std::size_t>(camera.width);
  const auto h = static_cast<std::size_t>(camera.height);
  depth_scratch_.resize(w * h);
  glReadPixels(0, 0, camera.width, camera.height, GL_DEPTH_COMPONENT, GL_FLOAT,
               depth_scratch_.data());
  out.depth.resize(w * h);
  const auto n = static_cast<float>(camera.near_plane);
  const auto f = static_cast<float>(camera.far_plane);
  for (std::size_t row = 0; row < h; ++row) {
    const float* src = depth_scratch_.data() + (h - 1 - row) * w;
    std::transform(src, src + w, out.depth.data() + row * w,
                   [n, f](float d) { return linearDepth(d, n, f); });
  }
}

}  // namespace reach::render
