// Cost of the camera sensor model on a 120x120 frame (the task camera's size): every effect at
// the strong preset's kind of values, then each alone.
#include <benchmark/benchmark.h>

#include <cstdint>

#include "reach/render/sensor_effects.h"

namespace {

using reach::render::Image;
using reach::sim::SensorParams;

// Flat regions with sharp edges, like a top-view frame: grey floor, brown table, blue disc,
// grey arm bars. JPEG's cost depends on the content, noise's and blur's do not.
Image syntheticFrame(int side) {
  Image image;
  image.width = side;
  image.height = side;
  image.rgb.resize(3 * static_cast<std::size_t>(side) * side);
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      std::uint8_t* p = &image.rgb[3 * (static_cast<std::size_t>(y) * side + x)];
      std::uint8_t r = 153, g = 153, b = 153;
      if (x > side / 10 && x < side - side / 10 && y > side / 8) r = 140, g = 90, b = 51;
      const int dx = x - 3 * side / 4, dy = y - side / 3;
      if (dx * dx + dy * dy < side * side / 400) r = 25, g = 38, b = 230;
      if (std::abs(x - y / 2 - side / 4) < side / 30) r = g = b = 160 - y / 4;
      p[0] = r;
      p[1] = g;
      p[2] = b;
    }
  }
  return image;
}

void sensorLoop(benchmark::State& state, const SensorParams& params) {
  const Image frame = syntheticFrame(120);
  Image image = frame;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    state.PauseTiming();
    image.rgb = frame.rgb;  // effects compound otherwise: noise on noise, blur on blur
    state.ResumeTiming();
    reach::render::applySensor(params, seed++, image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
}

SensorParams params(float blur, float noise, float shot, int jpeg) {
  SensorParams p;
  p.blur_sigma_px = blur;
  p.noise_sigma = noise;
  p.shot_noise = shot;
  p.jpeg_quality = jpeg;
  return p;
}

void BM_SensorNone(benchmark::State& s) { sensorLoop(s, params(0.0f, 0.0f, 0.0f, 0)); }
void BM_SensorAll(benchmark::State& s) { sensorLoop(s, params(1.0f, 3.0f, 0.05f, 85)); }
void BM_SensorBlur(benchmark::State& s) { sensorLoop(s, params(1.0f, 0.0f, 0.0f, 0)); }
void BM_SensorBlurWide(benchmark::State& s) { sensorLoop(s, params(5.0f, 0.0f, 0.0f, 0)); }
void BM_SensorNoise(benchmark::State& s) { sensorLoop(s, params(0.0f, 3.0f, 0.05f, 0)); }
void BM_SensorJpeg(benchmark::State& s) { sensorLoop(s, params(0.0f, 0.0f, 0.0f, 85)); }
BENCHMARK(BM_SensorNone)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SensorAll)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SensorBlur)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SensorBlurWide)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SensorNoise)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SensorJpeg)->Unit(benchmark::kMicrosecond);

}  // namespace
