// The SIMD paths a test can compare on this CPU, and a guard that restores the process-wide
// path whatever the test does. Shared by the kernel and layer tests.
#pragma once

#include <vector>

#include "reach/nn/simd_dispatch.h"

namespace reach::nn::test {

inline std::vector<simd::Path> availablePaths() {
  std::vector<simd::Path> paths{simd::Path::kGeneric};
  if (simd::avx2Supported()) paths.push_back(simd::Path::kAvx2);
  return paths;
}

class PathGuard {
 public:
  explicit PathGuard(simd::Path path) : previous_(simd::setActivePath(path)) {}
  ~PathGuard() { simd::setActivePath(previous_); }
  PathGuard(const PathGuard&) = delete;
  PathGuard& operator=(const PathGuard&) = delete;

 private:
  simd::Path previous_;
};

// Sets the AVX2 path's register width for the scope (simd::setWide).
class WideGuard {
 public:
  explicit WideGuard(bool wide) : previous_(simd::setWide(wide)) {}
  ~WideGuard() { simd::setWide(previous_); }
  WideGuard(const WideGuard&) = delete;
  WideGuard& operator=(const WideGuard&) = delete;

 private:
  bool previous_;
};

}  // namespace reach::nn::test
