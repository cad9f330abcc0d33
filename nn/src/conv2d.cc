#include "reach/nn/conv2d.h"

#include <cstdint>

namespace reach::nn {
namespace {

using Index = Eigen::Index;
template <typename T>
using ConstMap = Eigen::Map<const Mat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using Map = Eigen::Map<Mat<T>, 0, Eigen::OuterStride<>>;

// A patch block this size stays in L2 while the GEMM sweeps it once per 16 output channels,
// and Eigen's products (the generic path) pack it within their stack-allocation limit (128 KB)
// instead of on the heap. 128 to 256 KB measured alike.
constexpr Index kPatchBlockBytes = 128 * 1024;
constexpr Index kTileCols = 6;  // the AVX2 kernels' column tile

Index chunkFor(Index patch_size, Index elem) {
  const Index n = kPatchBlockBytes / (patch_size * elem) / kTileCols * kTileCols;
  return std::max(n, kTileCols);
}

template <typename T>
constexpr bool kAvx2Capable = std::is_same_v<T, float>;

// d = 0 wherever the ReLU output r is not positive. A plain loop the compiler turns into
// compares and masks: Eigen's select() is scalar and branches on the (random) sign.
template <typename T>
void maskBelowRelu(Index n, T* d, const T* r) {
  for (Index i = 0; i < n; ++i) d[i] = r[i] > T(0) ? d[i] : T(0);
}

void checkShape(const Conv2dShape& s) {
  if (s.in_channels < 1 || s.out_channels < 1 || s.kernel < 1 || s.stride < 1 || s.padding < 0 ||
      s.in_height < 1 || s.in_width < 1) {
    throw std::invalid_argument("Conv2d: channels, kernel, stride and size must be positive");
  }
  if (s.in_height + 2 * s.padding < s.kernel || s.in_width + 2 * s.padding < s.kernel) {
    throw std::invalid_argument("Conv2d: kernel larger than the padded input");
  }
}

}  // namespace

template <typename T>
Conv2d<T>::Conv2d(const Conv2dShape& shape) : shape_(shape) {
  checkShape(shape_);
  const Index k = shape_.patchSize();
  W = Mat<T>::Zero(shape_.out_channels, k);
  dW = Mat<T>::Zero(shape_.out_channels, k);
  b = Vec<T>::Zero(shape_.out_channels);
  db = Vec<T>::Zero(shape_.out_channels);
  chunk_ = chunkFor(k, sizeof(T));
  if (!shape_.pointwise()) cols_ = Mat<T>::Zero(k, chunk_);
  if (shape_.pointwise()) {
    input_grad_ = InputGradPath::kPointwise;
  } else if (shape_.stride == 1 && shape_.padding < shape_.kernel) {
    input_grad_ = InputGradPath::kGather;
  } else {
    input_grad_ = InputGradPath::kScatter;
  }
  switch (input_grad_) {
    case InputGradPath::kPointwise:
      wt_ = Mat<T>::Zero(k, shape_.out_channels);
      break;
    case InputGradPath::kGather:
      // At stride 1 the input gradient is itself a convolution: of dy, padded by k-1-p, with
      // the kernel flipped and its channel roles swapped.
      adjoint_ = {shape_.out_channels,
                  shape_.in_channels,
                  shape_.kernel,
                  1,
                  shape_.kernel - 1 - shape_.padding,
                  shape_.outHeight(),
                  shape_.outWidth()};
      adjoint_chunk_ = chunkFor(adjoint_.patchSize(), sizeof(T));
      wflip_ = Mat<T>::Zero(shape_.in_channels, adjoint_.patchSize());
      dy_cols_ = Mat<T>::Zero(adjoint_.patchSize(), adjoint_chunk_);
      break;
    case InputGradPath::kScatter:
      wt_ = Mat<T>::Zero(k, shape_.out_channels);
      dcols_ = Mat<T>::Zero(k, chunk_);
      break;
  }
}

template <typename T>
void Conv2d<T>::init(Init kind, Rng& rng) {
  const double taps = double{1} * shape_.kernel * shape_.kernel;
  drawWeights(kind, taps * shape_.in_channels, taps * shape_.out_channels, W, rng);
  b.setZero();
}

template <typename T>
void Conv2d<T>::forward(const ConstMatRef<T>& x, MatRef<T> y, bool relu) {
  const Index batch = batchOf(x);
  checkOutput(y.rows(), y.cols(), batch, "output");
  const Index total = batch * outPixels();
  for (Index q0 = 0; q0 < total; q0 += chunk_) {
    const Index n = std::min(chunk_, total - q0);
    Index ldc = 0;
    const T* cols = patches(x, q0, n, ldc);
    multiply(W, b.data(), cols, ldc, n, y.data() + q0 * y.outerStride(), y.outerStride(), relu);
  }
}

template <typename T>
void Conv2d<T>::backward(const ConstMatRef<T>& x, const ConstMatRef<T>& dy, MatRef<T>* dx,
                         const ConstMatRef<T>* relu_below) {
  const Index batch = batchOf(x);
  checkOutput(dy.rows(), dy.cols(), batch, "output gradient");
  if (dx) {
    if (dx->rows() != inChannels() || dx->cols() != x.cols()) {
      throw std::invalid_argument("Conv2d: input gradient shape differs from the input's");
    }
    if (relu_below && (relu_below->rows() != dx->rows() || relu_below->cols() != dx->cols())) {
      throw std::invalid_argument("Conv2d: relu_below shape differs from the input's");
    }
  }
  const bool gather = dx && input_grad_ == InputGradPath::kGather;
  InputGradient scattered{gather ? nullptr : dx, relu_below}, gathered{dx, relu_below};
  if (scattered.dx) wt_ = W.transpose();
  if (gather) flipWeights();
  const Index total = batch * outPixels(), lddy = dy.outerStride();
  for (Index q0 = 0; q0 < total; q0 += chunk_) {
    const Index n = std::min(chunk_, total - q0);
    Index ldc = 0;
    const T* cols = patches(x, q0, n, ldc);
    const T* dyq = dy.data() + q0 * lddy;
    accumulateParamGrads(dyq, lddy, cols, ldc, n);
    if (scattered.dx) scatterInputGrad(dyq, lddy, q0, n, scattered);
    // The input pixels about as far along as this chunk, while its part of dy is in cache.
    if (gather) gatherInputGrad(dy, (q0 + n) * inPixels() / outPixels(), gathered);
  }
  scattered.zeroUpTo(x.cols());
  scattered.finishBefore(x.cols());
}

template <typename T>
void Conv2d<T>::scatterInputGrad(const T* dy, Index lddy, Index q0, Index n, InputGradient& grad) {
  MatRef<T>& dx = *grad.dx;
  if (input_grad_ == InputGradPath::kPointwise) {
    // Each input pixel gets exactly one output pixel's gradient: written, not added.
    multiply(wt_, nullptr, dy, lddy, n, dx.data() + q0 * dx.outerStride(), dx.outerStride(), false);
    grad.zeroed = q0 + n;
    grad.finishBefore(q0 + n);
    return;
  }
  multiply(wt_, nullptr, dy, lddy, n, dcols_.data(), dcols_.outerStride(), false);
  grad.zeroUpTo(inputPixelsBefore(shape_, q0 + n));
  col2imAdd(shape_, dcols_.data(), q0, n, dx.data(), dx.outerStride());
  grad.finishBefore(firstInputPixelFrom(shape_, q0 + n));
}

template <typename T>
void Conv2d<T>::gatherInputGrad(const ConstMatRef<T>& dy, Index end, InputGradient& grad) {
  MatRef<T>& dx = *grad.dx;
  const Index ldx = dx.outerStride();
  for (Index q0 = grad.finished; q0 < end; q0 += adjoint_chunk_) {
    const Index n = std::min(adjoint_chunk_, end - q0);
    im2col(adjoint_, dy.data(), dy.outerStride(), q0, n, dy_cols_.data());
    multiply(wflip_, nullptr, dy_cols_.data(), dy_cols_.outerStride(), n, dx.data() + q0 * ldx, ldx,
             false);
    grad.finishBefore(q0 + n);
  }
}

// wflip_(c, (ky*k + kx)*C_out + o) = W(o, ((k-1-ky)*k + k-1-kx)*C_in + c).
template <typename T>
void Conv2d<T>::flipWeights() {
  const int k = shape_.kernel, cin = inChannels(), cout = outChannels();
  for (int tap = 0; tap < k * k; ++tap) {
    const int flipped = k * k - 1 - tap;
    wflip_.middleCols(Index{tap} * cout, cout) =
        W.middleCols(Index{flipped} * cin, cin).transpose();
  }
}

template <typename T>
void Conv2d<T>::InputGradient::zeroUpTo(Index end) {
  if (!dx || end <= zeroed) return;
  dx->middleCols(zeroed, end - zeroed).setZero();
  zeroed = end;
}

template <typename T>
void Conv2d<T>::InputGradient::finishBefore(Index end) {
  if (!dx || end <= finished) return;
  if (relu_below) {
    const Index rows = dx->rows(), ldd = dx->outerStride(), ldr = relu_below->outerStride();
    for (Index j = finished; j < end; ++j) {
      maskBelowRelu(rows, dx->data() + j * ldd, relu_below->data() + j * ldr);
    }
  }
  finished = end;
}

template <typename T>
Index Conv2d<T>::batchOf(const ConstMatRef<T>& x) const {
  if (W.size() == 0) throw std::logic_error("Conv2d: construct it with a shape first");
  if (x.rows() != inChannels() || x.cols() == 0 || x.cols() % inPixels() != 0) {
    throw std::invalid_argument("Conv2d: input must be in_channels x (in_height*in_width*batch)");
  }
  return x.cols() / inPixels();
}

template <typename T>
void Conv2d<T>::checkOutput(Index rows, Index cols, Index batch, const char* what) const {
  if (rows != outChannels() || cols != outPixels() * batch) {
    throw std::invalid_argument(std::string("Conv2d: ") + what +
                                " must be out_channels x (out_height*out_width*batch)");
  }
}

template <typename T>
const T* Conv2d<T>::patches(const ConstMatRef<T>& x, Index q0, Index n, Index& ld) {
  if (shape_.pointwise()) {
    ld = x.outerStride();
    return x.data() + q0 * ld;
  }
  ld = cols_.outerStride();
  im2col(shape_, x.data(), x.outerStride(), q0, n, cols_.data());
  return cols_.data();
}

template <typename T>
void Conv2d<T>::multiply(const Mat<T>& a, const T* bias, const T* x, Index ldx, Index n, T* y,
                         Index ldy, bool relu) const {
  if constexpr (kAvx2Capable<T>) {
    if (simd::useAvx2()) {
      avx2::denseForward(a.rows(), n, a.cols(), a.data(), a.outerStride(), bias, x, ldx, y, ldy,
                         relu);
      return;
    }
  }
  Map<T> out(y, a.rows(), n, Eigen::OuterStride<>(ldy));
  out.noalias() = a * ConstMap<T>(x, a.cols(), n, Eigen::OuterStride<>(ldx));
  if (bias) out.colwise() += Eigen::Map<const Vec<T>>(bias, a.rows());
  if (relu) out = out.cwiseMax(T(0));
}

template <typename T>
void Conv2d<T>::accumulateParamGrads(const T* dy, Index lddy, const T* cols, Index ldc, Index n) {
  const Index k = W.cols();
  if constexpr (kAvx2Capable<T>) {
    if (simd::useAvx2()) {
      avx2::denseGradParams(outChannels(), k, n, dy, lddy, cols, ldc, dW.data(), dW.outerStride(),
                            db.data());
      return;
    }
  }
  const ConstMap<T> g(dy, outChannels(), n, Eigen::OuterStride<>(lddy));
  dW.noalias() += g * ConstMap<T>(cols, k, n, Eigen::OuterStride<>(ldc)).transpose();
  db.noalias() += g.rowwise().sum();
}

template <typename T>
void Conv2d<T>::save(BinaryWriter& w) const {
  w.tag("conv2d");
  for (int v : {shape_.in_channels, shape_.out_channels, shape_.kernel, shape_.stride,
                shape_.padding, shape_.in_height, shape_.in_width}) {
    w.pod(static_cast<std::int32_t>(v));
  }
  w.matrix(W);
  w.vector(b);
}

template <typename T>
void Conv2d<T>::load(BinaryReader& r) {
  r.expectTag("conv2d");
  for (int v : {shape_.in_channels, shape_.out_channels, shape_.kernel, shape_.stride,
                shape_.padding, shape_.in_height, shape_.in_width}) {
    if (r.pod<std::int32_t>() != v) throw std::runtime_error("checkpoint: conv2d shape differs");
  }
  r.matrix(W);
  r.vector(b);
}

template struct Conv2d<float>;
template struct Conv2d<double>;

}  // namespace reach::nn
