#pragma once
// Which instruction set the float network kernels use, chosen once per process from the CPU
// (AVX2 + FMA when present) so one binary runs on any x86-64. REACH_SIMD=generic forces the
// portable Eigen path (REACH_SIMD=auto, the default, picks the best supported one), which is how
// both paths get tested and benchmarked on one machine.
// Where the CPU has AVX-512 (F and DQ), the AVX2 path runs its kernels on 512-bit registers
// ("wide"): every lane does the operations its 256-bit lane does, in the same order, so the
// results are the same bit for bit, and cores with full-width units (AMD Zen 5, Intel server
// cores) do twice the FMAs per cycle. REACH_SIMD=avx2 keeps 256-bit registers, avx512 insists on
// the wide form.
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

bool avx512Supported();
// The AVX2 path on 512-bit registers (same results; see above).
bool useWide();
// Switches the width for the whole process, like setActivePath; returns the previous setting.
// Throws std::invalid_argument for wide on a CPU without AVX-512.
bool setWide(bool wide);
// "generic", "avx2" or "avx2-512": the kernels now in use, for labels.
const char* kernelName();

}  // namespace reach::nn::simd
