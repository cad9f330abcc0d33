#pragma once
// 2-D convolution (cross-correlation, as in every deep-learning library) with zero padding,
// square kernels and a stride, in the style of Dense: gradients accumulate into dW/db until
// zeroGrad(), forward can fuse the ReLU that follows and backward the one that precedes.
//
// Layout. A feature map of one sample is a column-major (C x H*W) block: one column per pixel,
// the pixel's C channels contiguous (channels-last, HWC), pixels in row-major order (pixel
// index = row * W + col). A batch is `batch` such blocks side by side: a (C x H*W*batch)
// matrix. A uint8 RGB frame (row-major, 3 bytes per pixel) therefore maps straight onto a
// (3 x H*W) block. The output has the same layout with out_channels rows.
//
// Weights. W is (out_channels x K), K = k*k*in_channels, column (ky*k + kx)*in_channels + c
// holding the tap at kernel row ky, column kx, input channel c (see im2col.h).
//
// Method. The output pixels of the whole batch are cut into chunks that keep their patch block
// (K x chunk) in L2; each chunk is gathered (im2col) and multiplied, Y = W cols + b, by the
// AVX2 kernels of gemm.h for float where the CPU has them, by Eigen otherwise. Backward gathers
// the patches again instead of keeping them (they are k*k times the input) and adds dY cols^T
// to dW. At stride 1, dX is the convolution of dY with the flipped kernel, computed the same
// way, which writes each input pixel once; at larger strides W^T dY is scattered back patch
// by patch (col2im). All scratch is sized once at construction, per chunk, so the batch is
// free and no call allocates (on the Eigen path, Eigen packs patch blocks of up to 128 KB on the
// stack; larger ones, from kernels over some 6000 inputs, on the heap). A 1x1 kernel at stride
// 1 without padding skips the gathering altogether.
//
// forward and backward use the layer's scratch: one layer object per thread.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/binary_io.h"
#include "reach/nn/gemm.h"
#include "reach/nn/im2col.h"
#include "reach/nn/init.h"
#include "reach/nn/param_view.h"
#include "reach/nn/simd_dispatch.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

template <typename T>
struct Conv2d {
  Mat<T> W, dW;
  Vec<T> b, db;

  Conv2d() = default;
  explicit Conv2d(const Conv2dShape& shape);

  const Conv2dShape& shape() const { return shape_; }
  int inChannels() const { return shape_.in_channels; }
  int outChannels() const { return shape_.out_channels; }
  Eigen::Index inPixels() const { return shape_.inPixels(); }
  Eigen::Index outPixels() const { return shape_.outPixels(); }

  // He and Xavier by fan-in k*k*in_channels (Xavier's fan-out: k*k*out_channels).
  void init(Init kind, Rng& rng);

  // y (out_channels x out_pixels*batch) = conv(x) + b, then max(., 0) when relu; x is
  // (in_channels x in_pixels*batch).
  void forward(const ConstMatRef<T>& x, MatRef<T> y, bool relu = false);
  // Accumulates dW, db from upstream dy; writes dx when given (skip it for the first layer).
  // relu_below, when given, is the output of the ReLU that produced x: dx then comes out
  // already multiplied by that ReLU's derivative.
  void backward(const ConstMatRef<T>& x, const ConstMatRef<T>& dy, MatRef<T>* dx,
                const ConstMatRef<T>* relu_below = nullptr);
  void zeroGrad() {
    dW.setZero();
    db.setZero();
  }

  std::vector<ParamView<T>> params() {
    return {{W.data(), dW.data(), W.size()}, {b.data(), db.data(), b.size()}};
  }
  Eigen::Index numParams() const { return W.size() + b.size(); }
  // Multiply-accumulates of one forward pass over one sample (backward: the same for dW and
  // again for dX).
  double macsPerSample() const {
    return static_cast<double>(W.size()) * static_cast<double>(outPixels());
  }

  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

 private:
  Eigen::Index batchOf(const ConstMatRef<T>& x) const;
  void checkOutput(Eigen::Index rows, Eigen::Index cols, Eigen::Index batch,
                   const char* what) const;
  // How backward gets dx: straight from W^T dy (1x1, stride 1, no padding), as the convolution
  // of dy with the flipped kernel (stride 1), or by scattering W^T dy patch by patch.
  enum class InputGradPath { kPointwise, kGather, kScatter };

  // dx's progress through one backward (input pixels over the batch): zeroed just before the
  // scatter first reaches a part, masked by relu_below as soon as nothing more adds to it, so
  // both happen while that part is in cache.
  struct InputGradient {
    MatRef<T>* dx;
    const ConstMatRef<T>* relu_below;
    Eigen::Index zeroed = 0, finished = 0;
    void zeroUpTo(Eigen::Index end);
    void finishBefore(Eigen::Index end);
  };

  // The patch block of output pixels [q0, q0 + n) and its column stride.
  const T* patches(const ConstMatRef<T>& x, Eigen::Index q0, Eigen::Index n, Eigen::Index& ld);
  // y (a.rows() x n, stride ldy) = a x (+ bias, then ReLU when relu).
  void multiply(const Mat<T>& a, const T* bias, const T* x, Eigen::Index ldx, Eigen::Index n, T* y,
                Eigen::Index ldy, bool relu) const;
  void accumulateParamGrads(const T* dy, Eigen::Index lddy, const T* cols, Eigen::Index ldc,
                            Eigen::Index n);
  // dx for output pixels [q0, q0 + n) on the pointwise and scatter paths.
  void scatterInputGrad(const T* dy, Eigen::Index lddy, Eigen::Index q0, Eigen::Index n,
                        InputGradient& grad);
  // dx for input pixels [grad.finished, end) on the gather path.
  void gatherInputGrad(const ConstMatRef<T>& dy, Eigen::Index end, InputGradient& grad);
  void flipWeights();

  Conv2dShape shape_;
  InputGradPath input_grad_ = InputGradPath::kScatter;
  Eigen::Index chunk_ = 0;  // output pixels per im2col block
  Mat<T> cols_, dcols_;     // K x chunk_
  Mat<T> wt_;               // W^T (K x out_channels)
  Conv2dShape adjoint_;     // the gather path's convolution of dy
  Eigen::Index adjoint_chunk_ = 0;
  Mat<T> wflip_;    // in_channels x k*k*out_channels
  Mat<T> dy_cols_;  // patches of dy, k*k*out_channels x adjoint_chunk_
};

extern template struct Conv2d<float>;
extern template struct Conv2d<double>;

}  // namespace reach::nn
