#include "reach/nn/spatial_softargmax.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace reach::nn {
namespace {

// Channel c's entry of rows 2c + offset of one coordinate column.
template <typename T>
using Strided = Eigen::Map<const Vec<T>, 0, Eigen::InnerStride<2>>;

}  // namespace

template <typename T>
SpatialSoftArgmax<T>::SpatialSoftArgmax(int channels, int height, int width, int max_batch,
                                        const SoftArgmaxOptions& options)
    : channels_(channels),
      height_(height),
      width_(width),
      max_batch_(max_batch),
      learn_temperature_(options.learn_temperature) {
  if (channels < 1 || height < 1 || width < 1 || max_batch < 1) {
    throw std::invalid_argument("SpatialSoftArgmax: channels, size and max_batch must be positive");
  }
  if (!(options.inverse_temperature > 0.0)) {
    throw std::invalid_argument("SpatialSoftArgmax: the inverse temperature must be positive");
  }
  log_beta = Vec<T>::Constant(channels, static_cast<T>(std::log(options.inverse_temperature)));
  dlog_beta = Vec<T>::Zero(channels);
  ugrid_.resize(pixels());
  vgrid_.resize(pixels());
  const SoftArgmaxGrid& g = options.grid;
  for (int i = 0; i < height; ++i) {
    for (int j = 0; j < width; ++j) {
      ugrid_(Eigen::Index{i} * width + j) = static_cast<T>(g.u0 + j * g.du);
      vgrid_(Eigen::Index{i} * width + j) = static_cast<T>(g.v0 + i * g.dv);
    }
  }
  attention_ = Mat<T>::Zero(channels, pixels() * max_batch);
  attention_grad_ = Mat<T>::Zero(channels, pixels() * max_batch);
  for (Vec<T>* v : {&beta_, &max_, &sum_, &su_, &sv_, &gbar_}) *v = Vec<T>::Zero(channels);
  expected_ = Mat<T>::Zero(2 * channels, max_batch);
}

template <typename T>
void SpatialSoftArgmax<T>::forward(const ConstMatRef<T>& heat, MatRef<T> coords) {
  const int batch = batchOf(heat);
  if (coords.rows() != 2 * channels_ || coords.cols() != batch) {
    throw std::invalid_argument("SpatialSoftArgmax: coords must be 2*channels x batch");
  }
  const Eigen::Index n = pixels();
  beta_ = log_beta.array().exp();
  for (int s = 0; s < batch; ++s) {
    softmaxSample(heat.data() + s * n * heat.outerStride(), heat.outerStride(),
                  attention_.data() + s * n * channels_);
    for (int c = 0; c < channels_; ++c) {
      coords(2 * c, s) = expected_(2 * c, s) = su_(c);
      coords(2 * c + 1, s) = expected_(2 * c + 1, s) = sv_(c);
    }
  }
  forward_batch_ = batch;
  has_attention_grad_ = false;
}

// Plain loops over one sample's (C x n) block, channels innermost, which the compiler
// vectorises, and Eigen's vectorised exp over the whole block at once: per-column Eigen
// expressions of a few dozen channels cost more in set-up than in arithmetic.
template <typename T>
void SpatialSoftArgmax<T>::softmaxSample(const T* h, Eigen::Index ldh, T* a) {
  const Eigen::Index n = pixels(), nc = channels_;
  const T* beta = beta_.data();
  T* top = max_.data();
  // Subtracting each channel's largest logit keeps exp() in range whatever the scale; beta > 0,
  // so the largest logit is beta times the largest heat.
  for (Eigen::Index c = 0; c < nc; ++c) top[c] = h[c];
  for (Eigen::Index p = 1; p < n; ++p) {
    for (Eigen::Index c = 0; c < nc; ++c) top[c] = std::max(top[c], h[p * ldh + c]);
  }
  for (Eigen::Index c = 0; c < nc; ++c) top[c] *= beta[c];
  for (Eigen::Index p = 0; p < n; ++p) {
    for (Eigen::Index c = 0; c < nc; ++c) a[p * nc + c] = beta[c] * h[p * ldh + c] - top[c];
  }
  Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> flat(a, n * nc);
  flat = flat.exp();
  sum_.setZero();
  su_.setZero();
  sv_.setZero();
  T *sum = sum_.data(), *su = su_.data(), *sv = sv_.data();
  for (Eigen::Index p = 0; p < n; ++p) {
    const T u = ugrid_(p), v = vgrid_(p);
    for (Eigen::Index c = 0; c < nc; ++c) {
      sum[c] += a[p * nc + c];
      su[c] += u * a[p * nc + c];
      sv[c] += v * a[p * nc + c];
    }
  }
  for (Eigen::Index c = 0; c < nc; ++c) {
    sum[c] = T(1) / sum[c];
    su[c] *= sum[c];
    sv[c] *= sum[c];
  }
  for (Eigen::Index p = 0; p < n; ++p) {
    for (Eigen::Index c = 0; c < nc; ++c) a[p * nc + c] *= sum[c];
  }
}

template <typename T>
void SpatialSoftArgmax<T>::readout(const ConstMatRef<T>& features, MatRef<T> r) const {
  const int batch = batchOf(features);
  requireForward(batch);
  if (r.rows() != channels_ || r.cols() != batch) {
    throw std::invalid_argument("SpatialSoftArgmax: readout must be channels x batch");
  }
  const Eigen::Index n = pixels();
  for (int s = 0; s < batch; ++s) {
    r.col(s) =
        attention_.middleCols(s * n, n).cwiseProduct(features.middleCols(s * n, n)).rowwise().sum();
  }
}

template <typename T>
void SpatialSoftArgmax<T>::readoutBackward(const ConstMatRef<T>& features, const ConstMatRef<T>& dr,
                                           MatRef<T>* dfeatures) {
  const int batch = batchOf(features);
  requireForward(batch);
  if (dr.rows() != channels_ || dr.cols() != batch) {
    throw std::invalid_argument("SpatialSoftArgmax: readout gradient must be channels x batch");
  }
  if (dfeatures && (dfeatures->rows() != features.rows() || dfeatures->cols() != features.cols())) {
    throw std::invalid_argument("SpatialSoftArgmax: feature gradient shape differs");
  }
  const Eigen::Index n = pixels();
  for (int s = 0; s < batch; ++s) {
    const auto f = features.middleCols(s * n, n);
    const auto a = attention_.middleCols(s * n, n);
    auto g = attention_grad_.middleCols(s * n, n);
    for (Eigen::Index p = 0; p < n; ++p) {
      if (has_attention_grad_) {
        g.col(p) += f.col(p).cwiseProduct(dr.col(s));
      } else {
        g.col(p) = f.col(p).cwiseProduct(dr.col(s));
      }
      if (dfeatures) dfeatures->col(s * n + p) = a.col(p).cwiseProduct(dr.col(s));
    }
  }
  has_attention_grad_ = true;
}

template <typename T>
void SpatialSoftArgmax<T>::backward(const ConstMatRef<T>& heat, const ConstMatRef<T>& dcoords,
                                    MatRef<T> dheat) {
  const int batch = batchOf(heat);
  requireForward(batch);
  if (dcoords.rows() != 2 * channels_ || dcoords.cols() != batch) {
    throw std::invalid_argument(
        "SpatialSoftArgmax: coordinate gradient must be 2*channels x batch");
  }
  if (dheat.rows() != heat.rows() || dheat.cols() != heat.cols()) {
    throw std::invalid_argument("SpatialSoftArgmax: heat gradient shape differs");
  }
  const Eigen::Index n = pixels();
  for (int s = 0; s < batch; ++s) {
    const T* ga = has_attention_grad_ ? attention_grad_.data() + s * n * channels_ : nullptr;
    backwardSample(heat.data() + s * n * heat.outerStride(), heat.outerStride(),
                   attention_.data() + s * n * channels_, ga,
                   dcoords.data() + s * dcoords.outerStride(), expected_.data() + s * 2 * channels_,
                   dheat.data() + s * n * dheat.outerStride(), dheat.outerStride());
  }
}

// dL/dA(p) = gu u(p) + gv v(p) (+ the readouts' term ga); dL/dz = A (dL/dA - E_A[dL/dA]), where
// E_A[gu u + gv v] = gu E[u] + gv E[v]; z = beta h, so dL/dh = beta dL/dz and
// dL/dlog(beta) = sum_p dL/dz(p) z(p).
template <typename T>
void SpatialSoftArgmax<T>::backwardSample(const T* h, Eigen::Index ldh, const T* a, const T* ga,
                                          const T* g, const T* expected, T* dh, Eigen::Index lddh) {
  const Eigen::Index n = pixels(), nc = channels_;
  const T* beta = beta_.data();
  T* gbar = gbar_.data();
  T *gu = su_.data(), *gv = sv_.data();  // scratch: the coordinate gradients, contiguous
  for (Eigen::Index c = 0; c < nc; ++c) {
    gu[c] = g[2 * c];
    gv[c] = g[2 * c + 1];
    gbar[c] = gu[c] * expected[2 * c] + gv[c] * expected[2 * c + 1];
  }
  if (ga) {
    for (Eigen::Index p = 0; p < n; ++p) {
      for (Eigen::Index c = 0; c < nc; ++c) gbar[c] += a[p * nc + c] * ga[p * nc + c];
    }
  }
  T* dlb = dlog_beta.data();
  for (Eigen::Index p = 0; p < n; ++p) {
    const T u = ugrid_(p), v = vgrid_(p);
    for (Eigen::Index c = 0; c < nc; ++c) {
      const T da = gu[c] * u + gv[c] * v + (ga ? ga[p * nc + c] : T(0));
      const T dz = a[p * nc + c] * (da - gbar[c]);
      if (learn_temperature_) dlb[c] += dz * beta[c] * h[p * ldh + c];
      dh[p * lddh + c] = beta[c] * dz;
    }
  }
}

template <typename T>
std::vector<ParamView<T>> SpatialSoftArgmax<T>::params() {
  if (!learn_temperature_) return {};
  return {{log_beta.data(), dlog_beta.data(), log_beta.size()}};
}

template <typename T>
void SpatialSoftArgmax<T>::save(BinaryWriter& w) const {
  w.tag("spatial_softargmax");
  for (int v : {channels_, height_, width_}) w.pod(static_cast<std::int32_t>(v));
  w.vector(log_beta);
}

template <typename T>
void SpatialSoftArgmax<T>::load(BinaryReader& r) {
  r.expectTag("spatial_softargmax");
  for (int v : {channels_, height_, width_}) {
    if (r.pod<std::int32_t>() != v)
      throw std::runtime_error("checkpoint: soft-argmax shape differs");
  }
  r.vector(log_beta);
  // beta = exp(log beta) must be a finite float (e^88.7 is the largest).
  if ((log_beta.array() > T(80)).any()) r.fail("a log inverse temperature above 80");
}

template <typename T>
int SpatialSoftArgmax<T>::batchOf(const ConstMatRef<T>& map) const {
  const Eigen::Index n = pixels();
  if (map.rows() != channels_ || map.cols() == 0 || map.cols() % n != 0 ||
      map.cols() / n > max_batch_) {
    throw std::invalid_argument(
        "SpatialSoftArgmax: maps must be channels x (height*width*batch), batch <= max_batch");
  }
  return static_cast<int>(map.cols() / n);
}

template <typename T>
void SpatialSoftArgmax<T>::requireForward(int batch) const {
  if (batch != forward_batch_) {
    throw std::logic_error("SpatialSoftArgmax: call forward on this batch first");
  }
}

template class SpatialSoftArgmax<float>;
template class SpatialSoftArgmax<double>;

}  // namespace reach::nn
