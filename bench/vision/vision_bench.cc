// Vision benchmarks on frames a real reach-server renders (it is started here, headless):
// classical extraction and CNN inference per 120x120 frame on one core, and recording a data
// set end to end over gRPC. `build/bin/reach-bench-vision`.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>

#include "frame_recorder.h"
#include "reach/common/child_process.h"
#include "reach/vision/classical_extractor.h"
#include "reach/vision/cnn_extractor.h"
#include "reach/vision/cnn_training.h"
#include "reach/vision/dataset.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace {

namespace fs = std::filesystem;
using namespace reach::vision;

// One server and one recorded data set for the whole run.
struct Fixture {
  Fixture() {
    reach::ChildProcess::Options o;
    o.kill_with_parent = true;
    server = reach::startLocalReachServer("", {"--log-level", "warn"}, std::chrono::seconds(30), o);
    root = fs::temp_directory_path() / ("reach_bench_vision_" + std::to_string(::getpid()));
    fs::remove_all(root);
    RecordOptions r;
    r.out = (root / "frames").string();
    r.frames = 200;
    r.background = 4;
    recordDataset(server.address, {}, r);
    data = std::make_unique<Dataset>(Dataset::open(r.out));
    for (std::size_t i = 0; i < data->size(); ++i) frames.push_back(data->frame(i));
    for (const auto& f : data->backgroundFiles()) background.add(data->loadFrame(f));
  }
  ~Fixture() { fs::remove_all(root); }
  reach::LocalReachServer server;
  fs::path root;
  std::unique_ptr<Dataset> data;
  std::vector<Frame> frames;
  BackgroundModel background;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_ClassicalExtraction(benchmark::State& state) {
  Fixture& f = fixture();
  ClassicalExtractor ex(f.background, f.data->info().geometry);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const Extraction e = ex.extract(f.frames[i++ % f.frames.size()]);
    found += e.found();
    benchmark::DoNotOptimize(e.position);
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ClassicalExtraction)->Unit(benchmark::kMicrosecond);

// The CNN extractor as reach-vision train-cnn makes it (defaultCascade(): the locator, then
// the refiner on a crop), or with range(0) == 0 the locator alone at the locator's default
// network. Weights do not change the cost.
void BM_CnnInference(benchmark::State& state) {
  Fixture& f = fixture();
  const bool cascade = state.range(0) != 0;
  const CnnCascadeOptions options = defaultCascade();
  reach::Rng rng(1);
  CnnLocator locator(cascade ? options.locator.network : CnnConfig{}, 1);
  locator.init(rng);
  double macs = locator.macsPerFrame();
  std::optional<CnnLocator> refiner;
  if (cascade) {
    CnnConfig c = options.refiner.network;
    c.width = c.height = options.refiner.crop;
    refiner.emplace(c, 1);
    refiner->init(rng);
    macs += refiner->macsPerFrame();
  }
  CnnExtractor ex(CnnModel(std::move(locator), std::move(refiner)), f.data->info().geometry);
  std::size_t i = 0;
  for (auto _ : state) {
    const Extraction e = ex.extract(f.frames[i++ % f.frames.size()]);
    benchmark::DoNotOptimize(e.position);
  }
  state.counters["FLOP/s"] = benchmark::Counter(
      2.0 * macs * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CnnInference)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// One training step's network work of the autoencoder that latent agents use, on a batch
// of 64 frames: encoder and decoder forward, then backward into every parameter. FLOP: 2 per
// multiply-add, forward + backward taken as three forward passes (a slight overcount: the
// first layer computes no input gradient).
void BM_AutoencoderForwardBackward(benchmark::State& state) {
  Fixture& f = fixture();
  const int batch = 64;
  FeaturePointAutoencoder net(AutoencoderConfig{}, batch);
  reach::Rng rng(1);
  net.init(rng);
  for (int b = 0; b < batch; ++b) net.setInput(b, f.frames[b % f.frames.size()].rgb.data());
  const reach::nn::MatR drecon = reach::nn::MatR::Constant(net.reconSize(), batch, 1e-4f);
  const double decoder = 16.0 * 128 + 128.0 * 128 + 128.0 * net.reconSize();
  const double macs = 3.0 * (net.encoderMacsPerFrame() + decoder) * batch;
  for (auto _ : state) {
    net.zeroGrad();
    net.forward(batch);
    net.backward(batch, drecon);
    benchmark::ClobberMemory();
  }
  state.counters["FLOP/s"] = benchmark::Counter(
      2.0 * macs * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel("batch 64, 120x120 frames, 8 points, 40x40 reconstruction");
}
BENCHMARK(BM_AutoencoderForwardBackward)->Unit(benchmark::kMillisecond);

// Reset + frame (+ a frame without the target for the visible share) per frame, PNG files
// and the index written; arg 0: the arm at its initial pose, 1: at random poses; arg 1: the
// appearance preset (0 none, 1 mild, 2 strong: with depth for the visible share, the draw and
// an empty frame per frame).
void BM_DatasetRecording(benchmark::State& state) {
  Fixture& f = fixture();
  int run = 0;
  for (auto _ : state) {
    RecordOptions r;
    r.out = (f.root / ("record_" + std::to_string(run++))).string();
    r.frames = 2000;
    r.arm = state.range(0) ? "random" : "initial";
    r.appearance = std::array{"none", "mild", "strong"}[state.range(1)];
    const RecordStats s = recordDataset(f.server.address, {}, r);
    state.counters["frames/s"] = s.framesPerSecond();
    fs::remove_all(r.out);
  }
}
BENCHMARK(BM_DatasetRecording)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
