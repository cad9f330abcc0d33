#include "sensor_normal.h"

#include <array>
#include <cmath>
#include <numbers>

namespace reach::render::detail {
namespace {

constexpr double kScale = static_cast<double>(1 << NormalSampler::kFracBits);

std::int32_t toFixed(double z) { return static_cast<std::int32_t>(std::floor(z * kScale + 0.5)); }

// p <= 0.5 only: the upper half is its mirror, which keeps the table exactly antisymmetric and
// the tiny upper-tail probabilities free of the cancellation in 1 - p.
double lowerHalfInverse(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else {
    const double q = p - 0.5;
    const double r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  // Acklam's approximation is good to 1.2e-9 relative; one Halley step takes it to rounding.
  const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
  const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

}  // namespace

double NormalSampler::inverseNormalCdf(double p) {
  return p <= 0.5 ? lowerHalfInverse(p) : -lowerHalfInverse(1.0 - p);
}

const std::int32_t* NormalSampler::midpoints() {
  static const std::array<std::int32_t, kCells> values = [] {
    std::array<std::int32_t, kCells> t{};
    t[0] = t[kCells - 1] = kTailMark;
    for (std::uint32_t i = 1; i < kCells / 2; ++i) {
      t[i] = toFixed(lowerHalfInverse((i + 0.5) / kCells));
      t[kCells - 1 - i] = -t[i];
    }
    return t;
  }();
  return values.data();
}

std::int32_t NormalSampler::tail(std::uint32_t cell, std::uint64_t word) {
  // The position within the cell in (0, 1), never 0: a probability of 0 would be an infinite z.
  const double u = (static_cast<double>(word >> 11) + 0.5) * 0x1.0p-53;
  const double z = lowerHalfInverse(u / kCells);
  return cell == 0 ? toFixed(z) : -toFixed(z);
}

}  // namespace reach::render::detail
