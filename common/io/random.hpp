// The one random-number family of dnf4d: SplitMix64 to derive seeds, xoshiro256++ to draw.
// Portable (the same numbers on every platform and standard library, which std::*_distribution
// does not promise) and splittable: derive_seed(seed, stream, index) gives independent streams
// per chunk, instance or batch, so results do not depend on thread or process counts.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

namespace dnf {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A seed for item `index` of stream `stream` derived from `seed`.
inline uint64_t derive_seed(uint64_t seed, uint64_t stream, uint64_t index = 0) {
  uint64_t s = seed ^ 0x5851F42D4C957F2Dull;
  s = splitmix64(s) ^ (stream * 0xD1B54A32D192ED03ull);
  s = splitmix64(s) ^ (index * 0x8CB92BA72F3D8DD7ull);
  return splitmix64(s);
}

// A stream id from a label (FNV-1a), for derive_seed(seed, stream_id("identity"), i).
inline uint64_t stream_id(const std::string& label) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : label) h = (h ^ c) * 1099511628211ull;
  return h;
}

// xoshiro256++ (Blackman & Vigna), seeded through splitmix64.
class Rng {
 public:
  using State = std::array<uint64_t, 4>;
  explicit Rng(uint64_t seed = 0) {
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
  uint64_t operator()() { return next(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n) (n >= 1), by the multiply-shift map (bias below 2^-64 n).
  uint64_t below(uint64_t n) { return static_cast<uint64_t>((static_cast<unsigned __int128>(next()) * n) >> 64); }
  // Standard normal by Box-Muller (one value per call; simple and portable).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // The whole state, for checkpoints (resume continues the same stream).
  const State& state() const { return s_; }
  void set_state(const State& s) { s_ = s; }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  State s_;
};

// A uniformly random permutation of 0..n-1 (Fisher-Yates).
inline std::vector<int64_t> permutation(int64_t n, Rng& rng) {
  std::vector<int64_t> p(static_cast<size_t>(n));
  std::iota(p.begin(), p.end(), 0);
  for (int64_t i = n - 1; i > 0; --i) std::swap(p[i], p[rng.below(static_cast<uint64_t>(i + 1))]);
  return p;
}

// Stream ids of derive_seed used across modules (one list, so no two uses collide).
namespace streams {
inline constexpr uint64_t kCodes = 0x636f646573ull;        // auto-decoder code initialisation
inline constexpr uint64_t kEpoch = 0x65706f6368ull;        // per-epoch batch order
inline constexpr uint64_t kTraining = 0x747261696eull;     // the draws of the training steps
inline constexpr uint64_t kShapeNoise = 0x73686e6full;     // sample: shape noise per item
inline constexpr uint64_t kMotionNoise = 0x6d6f6e6full;    // sample: motion noise per item
}  // namespace streams

}  // namespace dnf
