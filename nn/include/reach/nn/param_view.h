#pragma once
// What an optimiser sees of a layer's parameters: a flat block of values and the gradients
// accumulated for them (same size), wherever the layer keeps them.
#include <Eigen/Core>

namespace reach::nn {

template <typename T>
struct ParamView {
  T* value;
  T* grad;
  Eigen::Index size;
};

}  // namespace reach::nn
