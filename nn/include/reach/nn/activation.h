#pragma once
// Element-wise activations. Backward takes the activation's output (not its input), which is
// all ReLU and tanh need and saves storing pre-activations.
#include "reach/nn/tensor.h"

namespace reach::nn {

enum class Activation { kIdentity, kRelu, kTanh };

template <typename T>
void activate(Activation a, MatRef<T> z) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      z = z.cwiseMax(T(0));
      break;
    case Activation::kTanh:
      z = z.array().tanh();
      break;
  }
}

// dz = dy * f'(.) where y = f(z); dy is updated in place.
template <typename T>
void activateBackward(Activation a, const ConstMatRef<T>& y, MatRef<T> dy) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kRelu:
      dy = (y.array() > T(0)).select(dy, T(0));
      break;
    case Activation::kTanh:
      dy.array() *= T(1) - y.array().square();
      break;
  }
}

}  // namespace reach::nn
