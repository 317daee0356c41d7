// Small, portable random numbers for reproducible sampling: the same seed gives the same
// numbers on every platform and standard library (std::*_distribution does not promise that),
// and per-chunk streams make results independent of the thread count.
#pragma once
#include <cmath>
#include <cstdint>

namespace dnf::geometry {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A seed for item `index` of stream `stream` (e.g. one chunk of samples) derived from `seed`.
inline uint64_t derive_seed(uint64_t seed, uint64_t stream, uint64_t index) {
  uint64_t s = seed ^ 0x5851F42D4C957F2Dull;
  s = splitmix64(s) ^ (stream * 0xD1B54A32D192ED03ull);
  s = splitmix64(s) ^ (index * 0x8CB92BA72F3D8DD7ull);
  return splitmix64(s);
}

// xoshiro256++ (Blackman & Vigna), seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
  }
  uint64_t next() {
    const uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal by Box-Muller (one value per call; simple and portable).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace dnf::geometry
