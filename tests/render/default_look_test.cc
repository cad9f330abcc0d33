// The default Lighting{} reproduces the frames rendered before lighting became configurable,
// byte for byte: sessions without appearance randomisation keep the images (and the vision
// models trained on them) they had. The CPU frames' hashes are pinned; they hold for builds
// without FMA contraction (the project builds for baseline x86-64, so none).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "reach/common/rng.h"
#include "test_scene.h"

namespace reach::render::testing {
namespace {

std::uint64_t fnv1a(const void* data, std::size_t bytes,
                    std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t frameHash(const Image& im) {
  const std::uint64_t h = fnv1a(im.rgb.data(), im.rgb.size());
  return fnv1a(im.depth.data(), im.depth.size() * sizeof(float), h);
}

// Random arm-like parts of every shape type over the table, and the task's arm.
std::vector<std::vector<sim::PosedShape>> scenes() {
  std::vector<std::vector<sim::PosedShape>> out;
  out.push_back({table(), target(0.3, -0.2)});
  out.push_back(armScene());
  Rng rng(23);
  for (int k = 0; k < 3; ++k) out.push_back(randomScene(rng));
  return out;
}

std::vector<CameraParams> cameras() {
  std::vector<CameraParams> out;
  for (int side : {120, 480}) {
    CameraParams top;
    top.width = top.height = side;
    out.push_back(top);
    out.push_back(obliqueCamera(side, side));
  }
  return out;
}

// Hashes of every scene under every camera, in order.
std::vector<std::uint64_t> hashes(Renderer& r) {
  std::vector<std::uint64_t> out;
  for (const auto& shapes : scenes()) {
    for (const CameraParams& camera : cameras())
      out.push_back(frameHash(r.render(shapes, camera, true)));
  }
  return out;
}

std::string hex(const std::vector<std::uint64_t>& h) {
  std::string out;
  char buf[32];
  for (std::uint64_t x : h) {
    std::snprintf(buf, sizeof buf, "0x%016llx, ", static_cast<unsigned long long>(x));
    out += buf;
  }
  return out;
}

// Hashed before lighting was configurable (fixed light, ambient 0.35, grey 0.6 background).
const std::vector<std::uint64_t> kCpuFrames = {
    0x0a94eee90a099511ull, 0x36f836fc774f295eull, 0x9b7111f7f5c12f90ull, 0x917a982d589f1b3aull,
    0x6095bd945d6b7748ull, 0x043ca01925d7e079ull, 0x10025a3ee03f2206ull, 0x832463f496f54d29ull,
    0xf5c0f22678517ebcull, 0x8c355e0002010d7dull, 0x8d9ad4480612412cull, 0xac2d4f6ac7eff6e9ull,
    0x005bf5a9abefe534ull, 0xad3ea29fc3d198b2ull, 0xe6c06d5d81274f35ull, 0x070cf890a3b56438ull,
    0xc3b80a8a23a4c4d1ull, 0xaad47be81a490fffull, 0x1a9adddfb43b8f8cull, 0xf6793be5ba0449aaull};
// The same frames from Mesa's llvmpipe on the machine they were pinned on; another GL driver
// rounds its own way.
constexpr const char* kPinnedGl = "llvmpipe (LLVM 15.0.6, 256 bits)";
const std::vector<std::uint64_t> kGlFrames = {
    0x6dbaab62f26a93f0ull, 0xc53bb637b4e8e307ull, 0x82c9f9192ff057cfull, 0xb1d9b75ea7e55dbaull,
    0xcca29eb3648b4bbeull, 0xb9b63b1ba1e3ef2cull, 0x4543196470ccb601ull, 0xbda85628e1687cb2ull,
    0xb49d8b515e60faceull, 0x572826b331dfb288ull, 0x438bf3a5f1d31ce4ull, 0x2cb58f6a757998bfull,
    0xb7233fb0fb04ab2aull, 0xe15b4954191b0208ull, 0x9a5fa6b9ee5b993dull, 0xb31c5086fbb0d6f1ull,
    0xb108dd44d8859a5eull, 0x4cfcafd940ad1139ull, 0xfa9bc1f878468d27ull, 0x2b865265b4f111d0ull};

TEST(DefaultLook, CpuFramesAreTheFramesOfTheFixedLight) {
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  EXPECT_EQ(hashes(*cpu), kCpuFrames) << "now: " << hex(hashes(*cpu));
}

TEST(DefaultLook, OpenGlFramesAreTheFramesOfTheFixedLight) {
  Renderer& gl = sharedRenderer();
  if (gl.description().rfind(kPinnedGl, 0) != 0) {
    GTEST_SKIP() << "pinned on " << kPinnedGl << ", this is " << gl.description();
  }
  EXPECT_EQ(hashes(gl), kGlFrames) << "now: " << hex(hashes(gl));
}

TEST(DefaultLook, TheOverloadsWithoutLightingUseTheDefault) {
  auto cpu = Renderer::create(Renderer::Backend::kCpu);
  const auto shapes = armScene();
  CameraParams camera;
  camera.width = camera.height = 64;
  for (Renderer* r : {cpu.get(), &sharedRenderer()}) {
    const Image plain = r->render(shapes, camera, true);
    const Image lit = r->render(shapes, camera, sim::Lighting{}, true);
    EXPECT_EQ(plain.rgb, lit.rgb);
    EXPECT_EQ(frameHash(plain), frameHash(lit));
    Image into;
    r->renderInto(shapes, camera, false, into);
    EXPECT_EQ(into.rgb, plain.rgb);
    EXPECT_TRUE(into.depth.empty());
  }
}

}  // namespace
}  // namespace reach::render::testing
