#pragma once
// AVX2/FMA float kernels for the three products of a dense layer over column-major blocks
// (one column per sample, leading dimension ld* = distance between columns, in floats).
// They are compiled for AVX2 inside an otherwise baseline translation unit and must only be
// called when simd::useAvx2() holds; Dense<float>, Conv2d<float> and Adam<float> do that
// dispatch.
// No Eigen here on purpose: Eigen code must never be compiled for two instruction sets.
#include <cstddef>

namespace reach::nn::avx2 {

using Index = std::ptrdiff_t;

// Y (m x n) = W (m x k) * X (k x n) + b, then max(Y, 0) when relu.
void denseForward(Index m, Index n, Index k, const float* w, Index ldw, const float* b,
                  const float* x, Index ldx, float* y, Index ldy, bool relu);

// dW (m x n) += dY (m x k) * X (n x k)^T and db (m) += row sums of dY; k is the batch.
void denseGradParams(Index m, Index n, Index k, const float* dy, Index lddy, const float* x,
                     Index ldx, float* dw, Index lddw, float* db);

// dX (m x n) = W (k x m)^T * dY (k x n); where relu_out is given, dX is zeroed wherever
// relu_out <= 0 (the ReLU derivative of the layer below, whose output relu_out is, m x n).
void denseGradInput(Index m, Index n, Index k, const float* w, Index ldw, const float* dy,
                    Index lddy, float* dx, Index lddx, const float* relu_out, Index ldr);

// One Adam update of n parameters with the bias corrections already folded into step and
// inv_sqrt_c2 (see Adam::step).
void adamStep(Index n, float* value, const float* grad, float* m, float* v, float beta1,
              float beta2, float step, float inv_sqrt_c2, float eps);

}  // namespace reach::nn::avx2
