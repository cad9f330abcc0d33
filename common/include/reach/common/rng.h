#pragma once
// Portable, seedable random numbers: xoshiro256++ seeded through splitmix64, with our own
// uniform and normal transforms (std:: distributions differ between standard libraries,
// which would break "same seed, same run" across machines). State is plain data, so it
// can be checkpointed.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace reach {

class Rng {
 public:
  using result_type = std::uint64_t;
  struct State {
    std::array<std::uint64_t, 4> s{};
    double cached_normal = 0.0;
    // A full word rather than a bool: the struct has no padding, so checkpoints that store
    // it raw are byte-reproducible.
    std::uint64_t has_cached_normal = 0;
  };
  static_assert(sizeof(State) == 6 * sizeof(std::uint64_t), "State must have no padding");

  explicit Rng(std::uint64_t seed = 0) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : state_.s) w = splitmix64(x);
    state_.has_cached_normal = 0;
  }
  // An independent stream for a named purpose, e.g. Rng(seed).derive(kStreamSpawn).
  static Rng derived(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t x = seed ^ (0x9E3779B97F4A7C15ULL * (stream + 1));
    return Rng(splitmix64(x));
  }

  std::uint64_t next() {
    auto& s = state_.s;
    const std::uint64_t result = rotl(s[0] + s[3], 23) + s[0];
    const std::uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
  }
  std::uint64_t operator()() { return next(); }
  static constexpr std::uint64_t min() { return 0; }
  static constexpr std::uint64_t max() { return ~0ULL; }

  // [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Integer in [0, n) (n > 0); Lemire's multiply-shift, slightly biased for huge n only.
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<unsigned __int128>(next()) * n) >> 64);
  }
  // Standard normal (Box-Muller, both values used).
  double normal() {
    if (state_.has_cached_normal) {
      state_.has_cached_normal = 0;
      return state_.cached_normal;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    state_.cached_normal = r * std::sin(a);
    state_.has_cached_normal = 1;
    return r * std::cos(a);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

  const State& state() const { return state_; }
  void setState(const State& s) { state_ = s; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  State state_;
};

}  // namespace reach
