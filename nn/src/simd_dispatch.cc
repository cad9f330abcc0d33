#include "reach/nn/simd_dispatch.h"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace reach::nn::simd {
namespace {

std::string wanted() {
  const char* env = std::getenv("REACH_SIMD");
  const std::string want = env && *env ? env : "auto";
  if (want != "auto" && want != "avx2" && want != "avx512" && want != "generic") {
    throw std::invalid_argument("REACH_SIMD must be auto, avx2, avx512 or generic, not '" + want +
                                "'");
  }
  return want;
}

Path choose() {
  if (wanted() == "generic") return Path::kGeneric;
  return avx2Supported() ? Path::kAvx2 : Path::kGeneric;
}

bool chooseWide() {
  const std::string want = wanted();
  if (want == "avx512" && !avx512Supported()) {
    throw std::invalid_argument("REACH_SIMD=avx512: this CPU lacks AVX-512 (F, DQ)");
  }
  return (want == "auto" || want == "avx512") && avx512Supported();
}

std::atomic<Path>& state() {
  static std::atomic<Path> path{choose()};
  return path;
}

std::atomic<bool>& wideState() {
  static std::atomic<bool> wide{chooseWide()};
  return wide;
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

bool avx512Supported() {
#if defined(__x86_64__) || defined(__i386__)
  static const bool supported = [] {
    __builtin_cpu_init();
    return avx2Supported() && __builtin_cpu_supports("avx512f") &&
           __builtin_cpu_supports("avx512dq");
  }();
  return supported;
#else
  return false;
#endif
}

bool useWide() { return wideState().load(std::memory_order_relaxed); }

bool setWide(bool wide) {
  if (wide && !avx512Supported()) throw std::invalid_argument("this CPU lacks AVX-512 (F, DQ)");
  return wideState().exchange(wide, std::memory_order_relaxed);
}

const char* kernelName() {
  if (!useAvx2()) return "generic";
  return useWide() ? "avx2-512" : "avx2";
}

}  // namespace reach::nn::simd
