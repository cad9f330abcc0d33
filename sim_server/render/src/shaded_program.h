#pragma once
// The one shader program: Lambert + ambient under a fixed light from above, flat colour per
// shape.
#include "gl_headers.h"

namespace reach::render {

class ShadedProgram {
 public:
  // Throws std::runtime_error with the GLSL log if compiling or linking fails.
  ShadedProgram();
  ~ShadedProgram();
  ShadedProgram(const ShadedProgram&) = delete;
  ShadedProgram& operator=(const ShadedProgram&) = delete;

  void use() const;
  // Column-major 4x4 clip-from-model, 3x3 world normal matrix, RGBA colour.
  void setShape(const float* mvp, const float* normal_matrix, const float* rgba) const;

  static constexpr GLuint kPositionAttrib = 0;
  static constexpr GLuint kNormalAttrib = 1;

 private:
  GLuint program_ = 0;
  GLint mvp_ = -1, normal_ = -1, color_ = -1;
};

}  // namespace reach::render
