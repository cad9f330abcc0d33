#pragma once
// Spatial soft-argmax (Levine et al., "End-to-end training of deep visuomotor policies"): each
// channel of a heat map becomes a probability map over its pixels, A_c = softmax_p(beta_c h_c),
// and the layer reports the expected image coordinates of each channel, a differentiable
// keypoint. Input maps use the layout of conv2d.h, (C x H*W*batch); the output is a column per
// sample (feature-major, like Dense) of 2C values: u_0, v_0, u_1, v_1, ...
//
// Map cell (row i, col j) sits at u = u0 + j*du, v = v0 + i*dv, so a map computed at a stride
// reports coordinates in the input image's pixels: a 3x3 convolution at stride 2 with padding
// 1 centres cell j on input pixel 2j, so du = 2 and u0 = 0 (0.5 where pixel centres count as
// i + 0.5).
//
// beta_c = exp(log_beta_c), one inverse temperature per channel, is learnable when asked for
// (params() then exposes it to an optimiser); the log keeps it positive.
//
// The attention A is kept from forward (readable through attention()) for readout() and
// backward: an attention-weighted readout r_c = sum_p A_c(p) F_c(p) of another map F, whose
// gradient readoutBackward() folds into both F and the heat logits.
//
// Call order per step: forward, any readout/readoutBackward, then backward. Scratch is sized
// for max_batch at construction; no call allocates.
#include <stdexcept>
#include <vector>

#include "reach/nn/binary_io.h"
#include "reach/nn/param_view.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

struct SoftArgmaxGrid {
  double u0 = 0.0, v0 = 0.0;  // coordinates of map cell (0, 0)
  double du = 1.0, dv = 1.0;  // steps per map column and per map row
};

struct SoftArgmaxOptions {
  SoftArgmaxGrid grid;
  double inverse_temperature = 1.0;  // initial beta of every channel
  bool learn_temperature = false;
};

template <typename T>
class SpatialSoftArgmax {
 public:
  Vec<T> log_beta, dlog_beta;  // per channel

  SpatialSoftArgmax() = default;
  SpatialSoftArgmax(int channels, int height, int width, int max_batch,
                    const SoftArgmaxOptions& options = {});

  int channels() const { return channels_; }
  Eigen::Index pixels() const { return Eigen::Index{height_} * width_; }
  int maxBatch() const { return max_batch_; }

  // coords (2C x batch) from heat (C x H*W*batch).
  void forward(const ConstMatRef<T>& heat, MatRef<T> coords);
  // The softmax per channel of the last forward, (C x H*W*batch).
  auto attention(int batch) const { return attention_.leftCols(batch * pixels()); }

  // r (C x batch): r_c = sum_p A_c(p) F_c(p) for features F (C x H*W*batch).
  void readout(const ConstMatRef<T>& features, MatRef<T> r) const;
  // From dr (C x batch): writes dF when given and keeps dr * F for backward's heat gradient
  // (several readouts add up).
  void readoutBackward(const ConstMatRef<T>& features, const ConstMatRef<T>& dr,
                       MatRef<T>* dfeatures);
  // d(loss)/d(heat) from d(loss)/d(coords) (2C x batch) and every readoutBackward since
  // forward; accumulates dlog_beta when the temperature is learnt.
  void backward(const ConstMatRef<T>& heat, const ConstMatRef<T>& dcoords, MatRef<T> dheat);

  void zeroGrad() { dlog_beta.setZero(); }
  std::vector<ParamView<T>> params();

  void save(BinaryWriter& w) const;
  void load(BinaryReader& r);

 private:
  int batchOf(const ConstMatRef<T>& map) const;
  // One sample: attention a (C x H*W, contiguous) from heat h; E[u], E[v] into su_, sv_.
  void softmaxSample(const T* h, Eigen::Index ldh, T* a);
  // One sample's heat gradient from the coordinate gradient g (2C) and, when given, the
  // readouts' attention gradient ga.
  void backwardSample(const T* h, Eigen::Index ldh, const T* a, const T* ga, const T* g,
                      const T* expected, T* dh, Eigen::Index lddh);
  void requireForward(int batch) const;

  int channels_ = 0, height_ = 0, width_ = 0, max_batch_ = 0;
  bool learn_temperature_ = false;
  Vec<T> ugrid_, vgrid_;               // coordinate of each pixel
  Mat<T> attention_, attention_grad_;  // C x H*W*max_batch
  bool has_attention_grad_ = false;
  int forward_batch_ = 0;
  Mat<T> expected_;                           // forward's coordinates, 2C x max_batch
  Vec<T> beta_, max_, sum_, su_, sv_, gbar_;  // per channel scratch
};

extern template class SpatialSoftArgmax<float>;
extern template class SpatialSoftArgmax<double>;

}  // namespace reach::nn
