#pragma once
// The shaded program: view_conditions.h's light model (ambient, Lambert, Blinn-Phong
// specular, shadows) over a per-shape colour, optionally textured (surface_texture.h).
#include <Eigen/Core>

#include "gl_headers.h"
#include "light_terms.h"
#include "shadow_map.h"
#include "surface_texture.h"

namespace reach::render {

// What a program variant computes; a frame uses the variants its light and shapes need.
struct ShadingFeatures {
  bool shadows = false;
  bool textured = false;
  bool specular = false;
  int index() const { return (shadows ? 1 : 0) | (textured ? 2 : 0) | (specular ? 4 : 0); }
};

class ShadedProgram {
 public:
  // Throws std::runtime_error with the GLSL log if compiling or linking fails.
  explicit ShadedProgram(const ShadingFeatures& features);
  ~ShadedProgram();
  ShadedProgram(const ShadedProgram&) = delete;
  ShadedProgram& operator=(const ShadedProgram&) = delete;

  // Binds the program (other passes bind theirs in between frames).
  void use() const;
  const ShadingFeatures& features() const { return features_; }
  // The frame's light; shadow: the light's camera, its map on kShadowUnit (a variant with
  // shadows needs one).
  void setFrame(const LightTerms& light, const Eigen::Vector3f& eye,
                const LightCamera* shadow) const;
  // Column-major 4x4 clip-from-model and world-from-model, 3x3 world normal matrix, RGBA
  // colour; texture: needed by a textured variant, ignored by the others.
  void setShape(const float* mvp, const float* model, const float* normal_matrix, const float* rgba,
                const TextureTerms* texture) const;

  static constexpr GLuint kPositionAttrib = 0;
  static constexpr GLuint kNormalAttrib = 1;
  static constexpr GLuint kShadowUnit = 1;

 private:
  ShadingFeatures features_;
  GLuint program_ = 0;
  GLint mvp_ = -1, model_ = -1, normal_ = -1, color_ = -1;
  GLint to_light_ = -1, light_colour_ = -1, ambient_ = -1, diffuse_ = -1, specular_ = -1,
        shininess_ = -1, eye_ = -1;
  GLint shadow_map_ = -1, shadow_from_world_ = -1, shadow_side_ = -1, shadow_bias_ = -1;
  GLint tex_grain_ = -1, tex_stains_ = -1, tex_streak_scale_ = -1, tex_stain_scale_ = -1,
        tex_streak_seed_ = -1, tex_stain_seed_ = -1;
};

}  // namespace reach::render
