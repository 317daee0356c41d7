// A small, portable random generator (SplitMix64): the same numbers on every platform and
// standard library, so synthetic data is byte-identical everywhere for a given seed.
#pragma once
#include <cstdint>
#include <string>

namespace dnf::synth {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Derives an independent seed from a parent seed and a label (FNV-1a of the label mixed in).
inline uint64_t derive_seed(uint64_t seed, const std::string& label, uint64_t index = 0) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : label) h = (h ^ c) * 1099511628211ull;
  uint64_t s = seed ^ (h + 0x632BE59BD9B4E019ull * (index + 1));
  splitmix64(s);
  return splitmix64(s);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitmix64(state_); }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int64_t integer(int64_t n) { return static_cast<int64_t>(uniform() * static_cast<double>(n)); }  // [0, n)
  double sign() { return uniform() < 0.5 ? -1.0 : 1.0; }

 private:
  uint64_t state_;
};

}  // namespace dnf::synth
