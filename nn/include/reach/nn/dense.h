#pragma once
// Fully connected layer Y = W X + b over a batch of columns. Gradients accumulate into
// dW/db until zeroGrad(), so several losses (or micro-batches) can share one optimiser step.
// Float layers run on the AVX2 kernels of gemm.h when the CPU has them (simd_dispatch.h), other
// types and CPUs on Eigen; either path can fuse the ReLU that follows (forward) or precedes
// (backward) a layer, which saves a pass over the activations.
#include <type_traits>

#include "reach/common/rng.h"
#include "reach/nn/gemm.h"
#include "reach/nn/init.h"
#include "reach/nn/simd_dispatch.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

template <typename T>
struct Dense {
  Mat<T> W, dW;
  Vec<T> b, db;

  Dense() = default;
  Dense(int in, int out) { resize(in, out); }

  void resize(int in, int out) {
    W = Mat<T>::Zero(out, in);
    dW = Mat<T>::Zero(out, in);
    b = Vec<T>::Zero(out);
    db = Vec<T>::Zero(out);
  }
  int in() const { return static_cast<int>(W.cols()); }
  int out() const { return static_cast<int>(W.rows()); }

  void init(Init kind, Rng& rng) {
    drawWeights(kind, in(), out(), W, rng);
    b.setZero();
  }

  void forward(const ConstMatRef<T>& x, MatRef<T> y) const { forward(x, y, false); }
  // y = max(W x + b, 0) when relu.
  void forward(const ConstMatRef<T>& x, MatRef<T> y, bool relu) const {
    if constexpr (std::is_same_v<T, float>) {
      if (simd::useAvx2()) {
        avx2::denseForward(out(), x.cols(), in(), W.data(), W.outerStride(), b.data(), x.data(),
                           x.outerStride(), y.data(), y.outerStride(), relu);
        return;
      }
    }
    y.noalias() = W * x;
    y.colwise() += b;
    if (relu) y = y.cwiseMax(T(0));
  }
  // Accumulates dW, db from upstream dy; writes dx when given (skip it for the first layer).
  void backward(const ConstMatRef<T>& x, const ConstMatRef<T>& dy, MatRef<T>* dx) {
    backward(x, dy, dx, nullptr);
  }
  // relu_below, when given, is the output of a ReLU that produced x: dx then comes out already
  // multiplied by that ReLU's derivative (zero wherever relu_below <= 0).
  void backward(const ConstMatRef<T>& x, const ConstMatRef<T>& dy, MatRef<T>* dx,
                const ConstMatRef<T>* relu_below) {
    if constexpr (std::is_same_v<T, float>) {
      if (simd::useAvx2()) {
        avx2::denseGradParams(out(), in(), dy.cols(), dy.data(), dy.outerStride(), x.data(),
                              x.outerStride(), dW.data(), dW.outerStride(), db.data());
        if (dx) backwardInput(dy, *dx, relu_below);
        return;
      }
    }
    dW.noalias() += dy * x.transpose();
    db.noalias() += dy.rowwise().sum();
    if (dx) backwardInput(dy, *dx, relu_below);
  }
  // Input gradient only (for backpropagating through a frozen critic).
  void backwardInput(const ConstMatRef<T>& dy, MatRef<T> dx) const {
    backwardInput(dy, dx, nullptr);
  }
  void backwardInput(const ConstMatRef<T>& dy, MatRef<T> dx,
                     const ConstMatRef<T>* relu_below) const {
    if constexpr (std::is_same_v<T, float>) {
      if (simd::useAvx2()) {
        avx2::denseGradInput(in(), dy.cols(), out(), W.data(), W.outerStride(), dy.data(),
                             dy.outerStride(), dx.data(), dx.outerStride(),
                             relu_below ? relu_below->data() : nullptr,
                             relu_below ? relu_below->outerStride() : 0);
        return;
      }
    }
    dx.noalias() = W.transpose() * dy;
    if (relu_below) dx = (relu_below->array() > T(0)).select(dx, T(0));
  }
  void zeroGrad() {
    dW.setZero();
    db.setZero();
  }
};

}  // namespace reach::nn
