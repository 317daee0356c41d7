// Surface sampling and per-sequence normalisation for the metrics (see point_cloud.hpp).
#include "common/metrics/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dnf::metrics {

uint64_t Rng::next() {
  uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

uint64_t mix_seed(uint64_t a, uint64_t b) {
  Rng r(a ^ (b * 0xd6e8feb86659fd93ULL + 0x632be59bd9b4e019ULL));
  r.next();
  return r.next();
}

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
  std::vector<double> cum(faces.size());
  double total = 0;
  for (size_t f = 0; f < faces.size(); ++f) {
    const float* a = v + 3 * faces[f][0];
    const float* b = v + 3 * faces[f][1];
    const float* c = v + 3 * faces[f][2];
    const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                 cz = e1[0] * e2[1] - e1[1] * e2[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    total += std::isfinite(area) ? area : 0.0;
    cum[f] = total;
  }
  if (!(total > 0)) throw std::invalid_argument("mesh has no surface area to sample");
  (void)nv;
  Rng rng(seed);
  for (int64_t i = 0; i < n; ++i) {
    const double u = rng.uniform() * total;
    size_t f = std::upper_bound(cum.begin(), cum.end(), u) - cum.begin();
    if (f >= faces.size()) f = faces.size() - 1;
    const double r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    const double wa = 1.0 - r1, wb = r1 * (1.0 - r2), wc = r1 * r2;
    const float* a = v + 3 * faces[f][0];
    const float* b = v + 3 * faces[f][1];
    const float* c = v + 3 * faces[f][2];
    for (int k = 0; k < 3; ++k) out[3 * i + k] = static_cast<float>(wa * a[k] + wb * b[k] + wc * c[k]);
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
