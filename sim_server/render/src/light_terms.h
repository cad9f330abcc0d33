#pragma once
// The per-frame constants of view_conditions.h's shading formula, computed once on the CPU
// and handed to both renderers (as uniforms to the shader), so that GL and the CPU rasteriser
// shade from the very same floats.
#include <Eigen/Core>

#include "reach/sim/view_conditions.h"

namespace reach::render {

struct LightTerms {
  Eigen::Vector3f to_light;  // unit
  Eigen::Vector3f colour;
  float ambient = 0.0f;
  float diffuse = 0.0f;      // intensity * (1 - ambient): the lambert term's weight
  Eigen::Vector3f specular;  // specular * intensity * colour
  float shininess = 1.0f;
  bool wants_specular = false;  // skip the half vector where it would add zero
};

// lighting must be validated.
inline LightTerms lightTerms(const sim::Lighting& l) {
  LightTerms t;
  // Eigen's normalized() of the default direction gives the bits the fixed light constant had
  // (the default frames depend on it).
  t.to_light = l.direction.normalized();
  t.colour = l.colour;
  t.ambient = l.ambient;
  t.diffuse = l.intensity * (1.0f - l.ambient);
  t.specular = (l.specular * l.intensity) * l.colour;
  t.shininess = l.shininess;
  t.wants_specular = t.specular.maxCoeff() > 0.0f;
  return t;
}

}  // namespace reach::render
