#pragma once
// Patch gathering for convolutions over channels-last maps (see conv2d.h for the layout): the
// receptive field of each output pixel becomes one column of a (K x n) block, K = k*k*C_in,
// ordered (ky, kx, c) with c fastest, so one input pixel's channels stay one contiguous run and
// a kernel row over consecutive input pixels is a single copy. Output pixels are numbered
// across the whole batch (q = sample * out_pixels + pixel), so a block may span samples and a
// small map still fills whole GEMM tiles.
#include <algorithm>
#include <cstring>

#include "reach/nn/tensor.h"

namespace reach::nn {

struct Conv2dShape {
  int in_channels = 1;
  int out_channels = 1;
  int kernel = 1;  // square kernel side
  int stride = 1;
  int padding = 0;  // zeros on every side
  int in_height = 1;
  int in_width = 1;

  int outHeight() const { return (in_height + 2 * padding - kernel) / stride + 1; }
  int outWidth() const { return (in_width + 2 * padding - kernel) / stride + 1; }
  Eigen::Index inPixels() const { return Eigen::Index{in_height} * in_width; }
  Eigen::Index outPixels() const { return Eigen::Index{outHeight()} * outWidth(); }
  Eigen::Index patchSize() const { return Eigen::Index{kernel} * kernel * in_channels; }
  // A 1x1 kernel at stride 1 without padding reads each pixel as it is: no patches needed.
  bool pointwise() const { return kernel == 1 && stride == 1 && padding == 0; }
  bool operator==(const Conv2dShape&) const = default;
};

namespace detail {

template <typename T>
using Run = Eigen::Map<Vec<T>>;
template <typename T>
using ConstRun = Eigen::Map<const Vec<T>>;

// Copies len values: runs of up to 64 bytes as two or four 16-byte blocks that may overlap,
// longer ones by memcpy. Patch rows are short (9 floats for an RGB 3x3 kernel), and a memcpy
// call, or a vector loop's scalar head and tail, would cost more than the copy itself.
template <typename T>
inline void copyShort(T* dst, const T* src, Eigen::Index len) {
  constexpr Eigen::Index kBlock = 16 / sizeof(T);
  auto block = [&](Eigen::Index at) { std::memcpy(dst + at, src + at, 16); };
  if (len < kBlock) {
    for (Eigen::Index i = 0; i < len; ++i) dst[i] = src[i];
  } else if (len <= 2 * kBlock) {
    block(0);
    block(len - kBlock);
  } else if (len <= 4 * kBlock) {
    block(0);
    block(kBlock);
    block(len - 2 * kBlock);
    block(len - kBlock);
  } else {
    std::memcpy(dst, src, sizeof(T) * len);
  }
}

// The part of one output pixel's receptive field that lies in the image: kernel rows
// [ky0, ky1), columns [kx0, kx1); tap (ky, kx) reads input pixel origin + ky*in_width + kx
// (over the batch). The rest falls on the zero padding.
struct PatchWindow {
  Eigen::Index origin;
  int ky0, ky1, kx0, kx1;
};

// Output pixels q0, q0 + 1, ... of the batch in turn. A plain value walked in a plain loop, so
// its state and the loop's constants stay in registers: behind a reference (a visitor lambda)
// every copy into the patch block would force them to be reloaded, since a memcpy store may
// alias anything.
class PatchWalker {
 public:
  PatchWalker(const Conv2dShape& s, Eigen::Index q0)
      : kernel_(s.kernel),
        stride_(s.stride),
        padding_(s.padding),
        in_height_(s.in_height),
        in_width_(s.in_width),
        out_height_(s.outHeight()),
        out_width_(s.outWidth()),
        in_pixels_(s.inPixels()) {
    const Eigen::Index out_pixels = s.outPixels();
    sample_ = q0 / out_pixels;
    oy_ = static_cast<int>(q0 % out_pixels / out_width_);
    ox_ = static_cast<int>(q0 % out_pixels % out_width_);
  }

  PatchWindow window() const {
    const int x0 = ox_ * stride_ - padding_, y0 = oy_ * stride_ - padding_;
    PatchWindow w;
    w.origin = sample_ * in_pixels_ + Eigen::Index{y0} * in_width_ + x0;
    w.kx0 = std::min(std::max(0, -x0), kernel_);
    w.kx1 = std::max(std::min(kernel_, in_width_ - x0), w.kx0);
    w.ky0 = std::min(std::max(0, -y0), kernel_);
    w.ky1 = std::max(std::min(kernel_, in_height_ - y0), w.ky0);
    return w;
  }

  void advance() {
    if (++ox_ < out_width_) return;
    ox_ = 0;
    if (++oy_ < out_height_) return;
    oy_ = 0;
    ++sample_;
  }

 private:
  int kernel_, stride_, padding_, in_height_, in_width_, out_height_, out_width_;
  Eigen::Index in_pixels_;
  Eigen::Index sample_;
  int oy_, ox_;
};

// The first input pixel (over the batch) of input row oy*stride - padding + row_offset, clamped
// to the image, in output pixel q's sample, oy being q's output row.
inline Eigen::Index inputRowStart(const Conv2dShape& s, Eigen::Index q, int row_offset) {
  const Eigen::Index sample = q / s.outPixels();
  const int oy = static_cast<int>(q % s.outPixels() / s.outWidth());
  const int row = std::clamp(oy * s.stride - s.padding + row_offset, 0, s.in_height);
  return sample * s.inPixels() + Eigen::Index{row} * s.in_width;
}

}  // namespace detail

// Output pixels q and later read no input pixel (over the batch) below this one.
inline Eigen::Index firstInputPixelFrom(const Conv2dShape& s, Eigen::Index q) {
  return detail::inputRowStart(s, q, 0);
}

// Output pixels before q read no input pixel at or above this one.
inline Eigen::Index inputPixelsBefore(const Conv2dShape& s, Eigen::Index q) {
  return q == 0 ? 0 : detail::inputRowStart(s, q - 1, s.kernel);
}

// cols (K x n, column stride K) = the patches of output pixels [q0, q0 + n) of x, whose pixel
// i (over the batch) starts at x + i * ldx.
template <typename T>
void im2col(const Conv2dShape& s, const T* x, Eigen::Index ldx, Eigen::Index q0, Eigen::Index n,
            T* cols) {
  const Eigen::Index k = s.patchSize(), cin = s.in_channels, row = Eigen::Index{s.kernel} * cin;
  const Eigen::Index width = s.in_width;
  const int kernel = s.kernel;
  detail::PatchWalker walk(s, q0);
  for (Eigen::Index j = 0; j < n; ++j, walk.advance()) {
    const detail::PatchWindow w = walk.window();
    T* col = cols + j * k;
    if (w.ky0 != 0 || w.ky1 != kernel || w.kx0 != 0 || w.kx1 != kernel) {
      std::fill(col, col + k, T(0));
    }
    const int taps = w.kx1 - w.kx0;
    for (int ky = w.ky0; ky < w.ky1; ++ky) {
      T* dst = col + ky * row + w.kx0 * cin;
      const T* src = x + (w.origin + ky * width + w.kx0) * ldx;
      if (ldx == cin) {
        detail::copyShort(dst, src, taps * cin);
        continue;
      }
      for (int t = 0; t < taps; ++t) detail::copyShort(dst + t * cin, src + t * ldx, cin);
    }
  }
}

// dx += the patches in dcols (K x n, column stride K) scattered back onto their input pixels:
// the adjoint of im2col.
template <typename T>
void col2imAdd(const Conv2dShape& s, const T* dcols, Eigen::Index q0, Eigen::Index n, T* dx,
               Eigen::Index lddx) {
  const Eigen::Index k = s.patchSize(), cin = s.in_channels, row = Eigen::Index{s.kernel} * cin;
  const Eigen::Index width = s.in_width;
  detail::PatchWalker walk(s, q0);
  for (Eigen::Index j = 0; j < n; ++j, walk.advance()) {
    const detail::PatchWindow w = walk.window();
    const int taps = w.kx1 - w.kx0;
    for (int ky = w.ky0; ky < w.ky1; ++ky) {
      const T* src = dcols + j * k + ky * row + w.kx0 * cin;
      T* dst = dx + (w.origin + ky * width + w.kx0) * lddx;
      if (lddx == cin) {
        detail::Run<T>(dst, taps * cin) += detail::ConstRun<T>(src, taps * cin);
        continue;
      }
      for (int t = 0; t < taps; ++t) {
        detail::Run<T>(dst + t * lddx, cin) += detail::ConstRun<T>(src + t * cin, cin);
      }
    }
  }
}

}  // namespace reach::nn
