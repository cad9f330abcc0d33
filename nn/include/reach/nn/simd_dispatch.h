#pragma once
// Which instruction set the float network kernels use, chosen once per process from the CPU
// (AVX2 + FMA when present) so one binary runs on any x86-64. REACH_SIMD=generic forces the
// portable Eigen path (REACH_SIMD=avx2 or auto, the default, pick the best supported one), which
// is how both paths get tested and benchmarked on one machine.
namespace reach::nn::simd {

enum class Path { kGeneric, kAvx2 };

bool avx2Supported();
Path activePath();
inline bool useAvx2() { return activePath() == Path::kAvx2; }
// Switches path for the whole process (tests and benchmarks compare paths in one run); not
// safe while another thread trains. Throws std::invalid_argument for a path this CPU lacks.
// Returns the previous path.
Path setActivePath(Path path);
const char* pathName(Path path);

}  // namespace reach::nn::simd
