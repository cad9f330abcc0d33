// Frame cost of the offscreen renderer on the task scene (table, target, ~20 arm primitives),
// including the round trip through the render thread and the readback.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "reach/render/png_codec.h"
#include "reach/render/renderer.h"

namespace {

using reach::sim::PosedShape;
using reach::sim::Shape;

PosedShape make(Shape::Type type, const Eigen::Vector3d& size, const Eigen::Isometry3d& pose,
                const Eigen::Vector4f& rgba) {
  PosedShape s;
  s.shape.type = type;
  s.shape.size = size;
  s.shape.rgba = rgba;
  s.pose = pose;
  return s;
}

// A bent arm over the table: the primitive count and sizes of the HoLLiE model, not its exact
// kinematics (the renderer's cost does not depend on those).
std::vector<PosedShape> taskScene() {
  const Eigen::Vector4f grey(0.6f, 0.6f, 0.62f, 1.0f);
  std::vector<PosedShape> scene;
  scene.push_back(make(Shape::Type::kBox, {1.3, 1.3, 0.05},
                       Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.0375)),
                       {0.55f, 0.35f, 0.2f, 1}));
  scene.push_back(make(Shape::Type::kCylinder, {0.0275, 0.115, 0},
                       Eigen::Isometry3d(Eigen::Translation3d(0.3, -0.2, 1.12)),
                       {0.1f, 0.15f, 0.9f, 1}));
  Eigen::Isometry3d joint(Eigen::Translation3d(0, 0.4, 1.0));
  const double lengths[] = {0.11, 0.35, 0.305, 0.10, 0.06};
  const double bends[] = {0.0, -0.9, 1.2, -0.4, 0.3};
  for (int i = 0; i < 5; ++i) {
    joint = joint * Eigen::AngleAxisd(bends[i], Eigen::Vector3d::UnitX());
    const Eigen::Isometry3d mid = joint * Eigen::Translation3d(0, 0, 0.5 * lengths[i]);
    scene.push_back(make(Shape::Type::kCapsule, {0.05, lengths[i], 0}, mid, grey));
    scene.push_back(make(Shape::Type::kSphere, {0.055, 0, 0}, joint, grey));
    scene.push_back(make(Shape::Type::kBox, {0.06, 0.06, 0.5 * lengths[i]}, mid, grey));
    joint = joint * Eigen::Translation3d(0, 0, lengths[i]);
  }
  for (int f = 0; f < 5; ++f) {  // fingers
    const Eigen::Isometry3d finger = joint * Eigen::Translation3d(0.02 * (f - 2), 0, 0.05);
    scene.push_back(make(Shape::Type::kCylinder, {0.008, 0.09, 0}, finger, grey));
  }
  return scene;
}

using Backend = reach::render::Renderer::Backend;

void renderLoop(benchmark::State& state, int width, int height, bool with_depth,
                Backend backend = Backend::kOpenGl,
                const reach::sim::Lighting& lighting = reach::sim::Lighting{},
                const reach::sim::SurfaceTexture& table_texture = {}) {
  const auto renderer = reach::render::Renderer::create(backend);
  std::vector<PosedShape> scene = taskScene();
  scene[0].shape.texture = table_texture;
  reach::CameraParams camera;
  camera.width = width;
  camera.height = height;
  reach::render::Image image;
  for (auto _ : state) {
    renderer->renderInto(scene, camera, lighting, with_depth, image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(renderer->description() + ", " + std::to_string(scene.size()) + " shapes");
}

void BM_RenderReadback(benchmark::State& state) {
  renderLoop(state, static_cast<int>(state.range(0)), static_cast<int>(state.range(0)), false);
}
BENCHMARK(BM_RenderReadback)->Arg(120)->Arg(480)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RenderWithDepth(benchmark::State& state) {
  renderLoop(state, static_cast<int>(state.range(0)), static_cast<int>(state.range(0)), true);
}
BENCHMARK(BM_RenderWithDepth)->Arg(120)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RenderVga(benchmark::State& state) { renderLoop(state, 640, 480, false); }
BENCHMARK(BM_RenderVga)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The CPU rasteriser (reach-server --renderer cpu, or auto without EGL), one thread.
void BM_RenderCpu(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  renderLoop(state, side, side, false, Backend::kCpu);
}
BENCHMARK(BM_RenderCpu)->Arg(120)->Arg(480)->Unit(benchmark::kMicrosecond)->UseRealTime();

// Appearance randomisation's most expensive look: specular highlights, shadow mapping (one
// more pass from the light) and the table's procedural texture, all at once.
reach::sim::Lighting everythingOn() {
  reach::sim::Lighting l;
  l.direction = {0.5f, 0.3f, 1.0f};
  l.specular = 0.5f;
  l.shininess = 24.0f;
  l.shadows = true;
  return l;
}
constexpr reach::sim::SurfaceTexture kGrainAndStains{0.25f, 0.3f, 0.05f, 7};

void BM_RenderAllLightingGl(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  renderLoop(state, side, side, false, Backend::kOpenGl, everythingOn(), kGrainAndStains);
}
BENCHMARK(BM_RenderAllLightingGl)->Arg(120)->Arg(480)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_RenderAllLightingCpu(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  renderLoop(state, side, side, false, Backend::kCpu, everythingOn(), kGrainAndStains);
}
BENCHMARK(BM_RenderAllLightingCpu)
    ->Arg(120)
    ->Arg(480)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// The per-frame floor: queue handoff, clear and readback with nothing to draw.
void BM_RenderEmptyScene(benchmark::State& state) {
  const auto renderer = reach::render::Renderer::create();
  const reach::CameraParams camera;
  reach::render::Image image;
  for (auto _ : state) {
    renderer->renderInto({}, camera, false, image);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderEmptyScene)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  const auto renderer = reach::render::Renderer::create();
  const std::vector<PosedShape> scene = taskScene();
  const reach::render::Image image = renderer->render(scene, reach::CameraParams{}, false);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string png = reach::render::encodePng(image);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
