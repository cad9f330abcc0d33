// A camera encoder's cost on one thread: three convolutions over 120x120 RGB frames, 3->16
// (k3 s2 p1, or k5 s2 p2: to 60x60), 16->32 k3 and 32->32 k3 (both s1 p1), ReLU after each.
// Training: forward + backward of a batch of 64 (no input gradient for the first layer, the
// ReLU derivative fused into the others'); inference: one frame forward. Single layers too,
// to see where the time goes. FLOP/s counts 2 per multiply-accumulate of every product
// (forward, dW, dX). Last, the soft-argmax head over the encoder's maps. The label names the kernel
// path: run once plain (AVX2 where the CPU has it) and once with REACH_SIMD=generic to compare.
#include <benchmark/benchmark.h>

#include <array>
#include <string>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/conv2d.h"
#include "reach/nn/keypoint_encoder.h"
#include "reach/nn/simd_dispatch.h"
#include "reach/nn/spatial_softargmax.h"

namespace reach::nn {
namespace {

using MatF = Mat<float>;

constexpr int kSide = 120;

std::array<Conv2dShape, 3> encoder(int first_kernel) {
  return {Conv2dShape{3, 16, first_kernel, 2, first_kernel / 2, kSide, kSide},
          Conv2dShape{16, 32, 3, 1, 1, kSide / 2, kSide / 2},
          Conv2dShape{32, 32, 3, 1, 1, kSide / 2, kSide / 2}};
}

MatF uniform(Eigen::Index rows, Eigen::Index cols, Rng& rng) {
  MatF m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(rng.uniform(0, 1));
  return m;
}

// The layers with their activations and gradients for `batch` frames.
struct Encoder {
  Encoder(int first_kernel, int batch) {
    Rng rng(1);
    input = uniform(3, Eigen::Index{kSide} * kSide * batch, rng);
    for (const Conv2dShape& s : encoder(first_kernel)) {
      layers.emplace_back(s);
      layers.back().init(Init::kHe, rng);
      acts.push_back(MatF::Zero(s.out_channels, s.outPixels() * batch));
      grads.push_back(uniform(s.out_channels, s.outPixels() * batch, rng));
    }
  }
  const MatF& in(size_t l) const { return l == 0 ? input : acts[l - 1]; }
  void forward() {
    for (size_t l = 0; l < layers.size(); ++l) layers[l].forward(in(l), acts[l], true);
  }
  // Upstream gradients stay fixed: what is timed is the arithmetic, not the values.
  void backward() {
    for (size_t l = layers.size(); l-- > 0;) {
      layers[l].zeroGrad();
      if (l == 0) {
        layers[l].backward(input, grads[0], nullptr);
        break;
      }
      MatRef<float> dx = grads[l - 1];
      const ConstMatRef<float> below = acts[l - 1];
      layers[l].backward(in(l), grads[l], &dx, &below);
    }
  }
  double forwardFlops(int batch) const {
    double macs = 0.0;
    for (const auto& layer : layers) macs += layer.macsPerSample();
    return 2.0 * macs * batch;
  }
  double backwardFlops(int batch) const {
    // dW for every layer, dX for all but the first.
    return 2.0 * forwardFlops(batch) - 2.0 * layers[0].macsPerSample() * batch;
  }

  MatF input;
  std::vector<Conv2d<float>> layers;
  std::vector<MatF> acts, grads;
};

void report(benchmark::State& state, double flops_per_iteration, const std::string& label) {
  state.counters["FLOP/s"] =
      benchmark::Counter(flops_per_iteration * state.iterations(), benchmark::Counter::kIsRate);
  state.SetLabel(label + " " + simd::kernelName());
}

void BM_EncoderTrain(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  Encoder enc(k, batch);
  for (auto _ : state) {
    enc.forward();
    enc.backward();
    benchmark::ClobberMemory();
  }
  report(state, enc.forwardFlops(batch) + enc.backwardFlops(batch),
         "forward+backward, first k" + std::to_string(k));
}

void BM_EncoderForward(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0)), batch = static_cast<int>(state.range(1));
  Encoder enc(k, batch);
  for (auto _ : state) {
    enc.forward();
    benchmark::ClobberMemory();
  }
  report(state, enc.forwardFlops(batch),
         (batch == 1 ? "inference, first k" : "forward, first k") + std::to_string(k));
}

// One layer of the k3 encoder (0, 1, 2) or the k5 first layer (3), batch 64.
void BM_Layer(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const bool backward = state.range(1) != 0;
  const int batch = 64;
  Encoder enc(which == 3 ? 5 : 3, batch);
  const size_t l = which == 3 ? 0 : static_cast<size_t>(which);
  Conv2d<float>& layer = enc.layers[l];
  const double macs = layer.macsPerSample() * batch;
  double flops = 2.0 * macs;
  for (auto _ : state) {
    if (!backward) {
      layer.forward(enc.in(l), enc.acts[l], true);
    } else if (l == 0) {
      layer.backward(enc.input, enc.grads[0], nullptr);
    } else {
      MatRef<float> dx = enc.grads[l - 1];
      const ConstMatRef<float> below = enc.acts[l - 1];
      layer.backward(enc.in(l), enc.grads[l], &dx, &below);
    }
    benchmark::ClobberMemory();
  }
  if (backward && l > 0) flops *= 2.0;
  const Conv2dShape& s = layer.shape();
  report(state, flops,
         std::string(backward ? "backward " : "forward ") + std::to_string(s.in_channels) + "->" +
             std::to_string(s.out_channels) + " k" + std::to_string(s.kernel) + " s" +
             std::to_string(s.stride));
}

// The keypoint head such an encoder feeds: soft-argmax over its 32 maps of 60x60, forward and
// backward (temperature learnt), per batch.
void BM_SoftArgmax(benchmark::State& state) {
  const int batch = static_cast<int>(state.range(0)), channels = 32, side = kSide / 2;
  SoftArgmaxOptions options;
  options.learn_temperature = true;
  SpatialSoftArgmax<float> head(channels, side, side, batch, options);
  Rng rng(2);
  const MatF heat = uniform(channels, Eigen::Index{side} * side * batch, rng);
  const MatF dcoords = uniform(2 * channels, batch, rng);
  MatF coords(2 * channels, batch), dheat(heat.rows(), heat.cols());
  for (auto _ : state) {
    head.forward(heat, coords);
    head.backward(heat, dcoords, dheat);
    benchmark::ClobberMemory();
  }
  state.SetLabel("forward+backward 32 maps 60x60");
}

// The pixel actor's keypoint encoder (rl_client/experiments/pixels_sac_a3_dense.yaml): 40x40
// frames, 3 -> 8 at stride 2, 8 -> 8, 8 -> 8 points, soft-argmax; forward and backward into its
// parameters for one actor update's batch of 64 (FLOP: the convolutions' multiply-adds x 2,
// backward counted as two forwards, an overcount for the first layer).
void BM_PixelActorEncoder(benchmark::State& state) {
  const int batch = 64, side = 40;
  KeypointEncoder<float> enc({side, side, 8, 8, 8}, batch);
  Rng rng(4);
  enc.init(rng);
  std::vector<std::uint8_t> frame(side * side * 3);
  for (int b = 0; b < batch; ++b) {
    for (auto& v : frame) v = static_cast<std::uint8_t>(rng.next() % 256);
    enc.setInput(b, frame.data());
  }
  const MatF dfeat = MatF::Constant(enc.featureSize(), batch, 1e-3f);
  for (auto _ : state) {
    enc.zeroGrad();
    enc.forward(batch);
    enc.backward(batch, dfeat);
    benchmark::ClobberMemory();
  }
  report(state, 3.0 * 2.0 * enc.macsPerFrame() * batch, "forward+backward batch 64, 40x40");
}
BENCHMARK(BM_PixelActorEncoder)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_EncoderTrain)
    ->ArgNames({"k", "batch"})
    ->Args({3, 64})
    ->Args({5, 64})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncoderForward)
    ->ArgNames({"k", "batch"})
    ->Args({3, 64})
    ->Args({3, 1})
    ->Args({5, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Layer)
    ->ArgNames({"layer", "backward"})
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SoftArgmax)->ArgName("batch")->Arg(64)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace reach::nn

BENCHMARK_MAIN();
