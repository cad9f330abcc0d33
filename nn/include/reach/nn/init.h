#pragma once
// Weight initialisation shared by the layers, so dense and convolution layers draw alike.
#include <cmath>

#include "reach/common/rng.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

enum class Init { kHe, kXavier, kUniformSmall };

// He (ReLU layers) and Xavier (tanh/linear) use normal draws; kUniformSmall is the +-3e-3
// output-layer init of DDPG, which keeps initial actions and Q values near zero. Draws go in
// storage order, one per entry, so a layer's init is reproducible from the RNG state alone.
template <typename T>
void drawWeights(Init kind, double fan_in, double fan_out, Mat<T>& w, Rng& rng) {
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    double v = 0.0;
    switch (kind) {
      case Init::kHe:
        v = rng.normal() * std::sqrt(2.0 / fan_in);
        break;
      case Init::kXavier:
        v = rng.normal() * std::sqrt(2.0 / (fan_in + fan_out));
        break;
      case Init::kUniformSmall:
        v = rng.uniform(-3e-3, 3e-3);
        break;
    }
    w.data()[i] = static_cast<T>(v);
  }
}

}  // namespace reach::nn
