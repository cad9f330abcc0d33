#pragma once
// The sensor noise's standard normals: the inverse normal CDF at the midpoints of 2^16 cells of
// equal probability, indexed by 16 random bits, so four normals per Rng word. Box-Muller's log,
// sqrt, sin and cos per pair cost more than the rest of the sensor model; a table lookup costs a
// load. Within a cell no interpolation: the CDF is then off by at most half a cell (7.6e-6), and
// within |z| < 3.9 a cell is narrower than 0.06 sigma (0.001 sigma for |z| < 2), far below an
// 8-bit level at any noise the sensor allows. The two outer cells, which reach to infinity, are
// sampled exactly from one more word each.
// Values are fixed point, z * 2^kFracBits, so that what follows stays integer.
#include <climits>
#include <cstddef>
#include <cstdint>

#include "reach/common/rng.h"

namespace reach::render::detail {

class NormalSampler {
 public:
  static constexpr int kFracBits = 12;
  static constexpr int kIndexBits = 16;

  // n normals into z. Word k gives draws 4k to 4k + 3 from its bits 0-15, 16-31, 32-47 and
  // 48-63; then each of those four in an outer cell, in that order, takes the next word for
  // its position within the cell.
  static void fill(Rng& rng, std::int32_t* z, std::size_t n) {
    const std::int32_t* table = midpoints();
    // A copy whose address nothing sees, so that its state stays in registers across tail().
    Rng local = rng;
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      const std::uint64_t word = local.next();
      for (int k = 0; k < 4; ++k) z[i + k] = table[(word >> (16 * k)) & 0xFFFF];
      // Rarely true (1 word in 8192): the outer cells' entries are kTailMark.
      if (z[i] == kTailMark || z[i + 1] == kTailMark || z[i + 2] == kTailMark ||
          z[i + 3] == kTailMark) [[unlikely]] {
        for (int k = 0; k < 4; ++k) {
          if (z[i + k] == kTailMark) z[i + k] = tail((word >> (16 * k)) & 0xFFFF, local.next());
        }
      }
    }
    if (i < n) {
      const std::uint64_t word = local.next();
      for (int k = 0; i + k < n; ++k) {
        z[i + k] = table[(word >> (16 * k)) & 0xFFFF];
        if (z[i + k] == kTailMark) z[i + k] = tail((word >> (16 * k)) & 0xFFFF, local.next());
      }
    }
    rng = local;
  }

  // z for probability p in (0, 1), to about 1e-15 (Acklam's rational approximation refined by one
  // Halley step on erfc). Only for the table and the tails; the per-draw path never calls it.
  static double inverseNormalCdf(double p);

 private:
  static constexpr std::uint32_t kCells = 1u << kIndexBits;
  static constexpr std::int32_t kTailMark = INT32_MIN;  // no midpoint is this far out
  static const std::int32_t* midpoints();
  static std::int32_t tail(std::uint32_t cell, std::uint64_t word);
};

}  // namespace reach::render::detail
