#include <cmath>
#include <stdexcept>
#include <string>

#include "reach/render/renderer.h"

namespace reach::render {
namespace {

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("lighting " + what);
}

void requireIn(float v, float lo, float hi, const char* name) {
  // The negated comparison also catches NaN.
  if (!(v >= lo && v <= hi)) {
    reject(std::string(name) + " = " + std::to_string(v) + " outside [" + std::to_string(lo) +
           ", " + std::to_string(hi) + "] or not finite");
  }
}

void requireChannelsIn(const Eigen::Vector3f& v, float lo, float hi, const char* name) {
  for (int k = 0; k < 3; ++k) {
    if (!(v[k] >= lo && v[k] <= hi)) {
      reject(std::string(name) + " channel " + std::to_string(k) + " = " + std::to_string(v[k]) +
             " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "] or not finite");
    }
  }
}

}  // namespace

void validateLighting(const sim::Lighting& l) {
  if (!l.direction.allFinite()) reject("direction is not finite");
  if (l.direction.squaredNorm() < 1e-12f) reject("direction is zero");
  requireChannelsIn(l.colour, 0.0f, 4.0f, "colour");
  requireIn(l.intensity, 0.0f, 4.0f, "intensity");
  requireIn(l.ambient, 0.0f, 1.0f, "ambient");
  requireIn(l.specular, 0.0f, 2.0f, "specular");
  requireIn(l.shininess, 1.0f, 512.0f, "shininess");
  requireChannelsIn(l.background, 0.0f, 1.0f, "background");
}

}  // namespace reach::render
