// Surface sampling and per-sequence normalisation for the metrics (see point_cloud.hpp).
#include "common/metrics/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/geometry/sampling.hpp"
#include "common/io/random.hpp"

namespace dnf::metrics {

uint64_t mix_seed(uint64_t a, uint64_t b) { return derive_seed(a, b); }

uint64_t content_hash(const MeshSequence& s) {
  uint64_t h = 1469598103934665603ULL;
  auto feed = [&h](const void* p, size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  feed(&s.num_frames, sizeof s.num_frames);
  feed(&s.num_vertices, sizeof s.num_vertices);
  feed(s.positions.data(), s.positions.size() * sizeof(float));
  feed(s.faces.data(), s.faces.size() * sizeof(Tri));
  return h;
}

void sample_surface(const float* v, int64_t nv, const std::vector<Tri>& faces, int64_t n, uint64_t seed,
                    float* out) {
  const geometry::AreaSampler sampler(v, nv, faces, "mesh to sample");
  Rng rng(seed);
  std::array<float, 3> w;
  for (int64_t i = 0; i < n; ++i) {
    const Tri& t = faces[sampler.sample(rng, w)];
    for (int k = 0; k < 3; ++k)
      out[3 * i + k] = w[0] * v[3 * t[0] + k] + w[1] * v[3 * t[1] + k] + w[2] * v[3 * t[2] + k];
  }
}

SequenceCloud sample_sequence(const MeshSequence& s, int64_t n, uint64_t seed, int64_t frames) {
  SequenceCloud c;
  c.frames = frames > 0 ? std::min(frames, s.num_frames) : s.num_frames;
  c.points = n;
  c.xyz.resize(static_cast<size_t>(c.frames * n * 3));
  for (int64_t f = 0; f < c.frames; ++f)
    sample_surface(s.frame(f), s.num_vertices, s.faces, n, mix_seed(seed, static_cast<uint64_t>(f)), c.frame(f));
  return c;
}

CloudNormalization normalize_sequence(SequenceCloud& c, double target) {
  CloudNormalization out;
  out.centers.resize(c.frames);
  double extent = 0;
  for (int64_t f = 0; f < c.frames; ++f) {
    float* p = c.frame(f);
    double m[3] = {0, 0, 0};
    for (int64_t i = 0; i < c.points; ++i)
      for (int k = 0; k < 3; ++k) m[k] += p[3 * i + k];
    for (int k = 0; k < 3; ++k) m[k] /= std::max<int64_t>(c.points, 1);
    out.centers[f] = {m[0], m[1], m[2]};
    for (int64_t i = 0; i < c.points; ++i)
      for (int k = 0; k < 3; ++k) extent = std::max(extent, std::abs(p[3 * i + k] - m[k]));
  }
  out.scale = extent > 0 ? target / extent : 1.0;
  for (int64_t f = 0; f < c.frames; ++f) {
    float* p = c.frame(f);
    const auto& m = out.centers[f];
    for (int64_t i = 0; i < c.points; ++i)
      for (int k = 0; k < 3; ++k) p[3 * i + k] = static_cast<float>((p[3 * i + k] - m[k]) * out.scale);
  }
  return out;
}

}  // namespace dnf::metrics
