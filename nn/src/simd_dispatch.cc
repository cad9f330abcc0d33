#include "reach/nn/simd_dispatch.h"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace reach::nn::simd {
namespace {

Path choose() {
  const char* env = std::getenv("REACH_SIMD");
  const std::string want = env ? env : "auto";
  if (want == "generic") return Path::kGeneric;
  if (want == "auto" || want == "avx2" || want.empty()) {
    return avx2Supported() ? Path::kAvx2 : Path::kGeneric;
  }
  throw std::invalid_argument("REACH_SIMD must be auto, avx2 or generic, not '" + want + "'");
}

std::atomic<Path>& state() {
  static std::atomic<Path> path{choose()};
  return path;
}

}  // namespace

bool avx2Supported() {
#if defined(__x86_64__) || defined(__i386__)
  // cpu_init makes the check valid even when first reached from a static initialiser.
  static const bool supported = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  }();
  return supported;
#else
  return false;
#endif
}

Path activePath() { return state().load(std::memory_order_relaxed); }

Path setActivePath(Path path) {
  if (path == Path::kAvx2 && !avx2Supported()) {
    throw std::invalid_argument("this CPU lacks AVX2/FMA");
  }
  return state().exchange(path, std::memory_order_relaxed);
}

const char* pathName(Path path) { return path == Path::kAvx2 ? "avx2" : "generic"; }

}  // namespace reach::nn::simd
