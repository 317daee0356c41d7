// Blocked brute-force Chamfer distance (see chamfer.hpp). For clouds of a few thousand points
// a SIMD scan of the full distance matrix beats a k-d tree: 2,048 x 2,048 is 4M distances, and
// one pass gives the nearest neighbour in both directions.
#include "common/metrics/chamfer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

// The v16 helpers are inlined into each target clone; their by-value ABI never crosses a call.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace dnf::metrics {

namespace {
constexpr int kLanes = 16;
constexpr float kFar = 1e15f;  // padding coordinate: squared distances ~1e30, still finite
typedef float v16 __attribute__((vector_size(64)));

inline v16 load(const float* p) {
  v16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(float* p, v16 v) { std::memcpy(p, &v, sizeof v); }
inline v16 vmin(v16 a, v16 b) { return a < b ? a : b; }
inline v16 splat(float x) { return v16{} + x; }

// Sum over rows of A of the nearest squared distance into B; colmin[j] receives the nearest
// squared distance of B's point j into A.
__attribute__((target_clones("avx512f", "avx2", "default")))
double chamfer_kernel(const float* A, int64_t na, int64_t pa, const float* B, int64_t pb, float* colmin) {
  const float* ax = A;
  const float* ay = A + pa;
  const float* az = A + 2 * pa;
  const float* bx = B;
  const float* by = B + pb;
  const float* bz = B + 2 * pb;
  const float inf = std::numeric_limits<float>::infinity();
  for (int64_t j = 0; j < pb; ++j) colmin[j] = inf;
  double sum = 0;
  for (int64_t i0 = 0; i0 < na; i0 += 4) {
    int64_t idx[4];
    for (int r = 0; r < 4; ++r) idx[r] = std::min<int64_t>(i0 + r, na - 1);
    const v16 x0 = splat(ax[idx[0]]), y0 = splat(ay[idx[0]]), z0 = splat(az[idx[0]]);
    const v16 x1 = splat(ax[idx[1]]), y1 = splat(ay[idx[1]]), z1 = splat(az[idx[1]]);
    const v16 x2 = splat(ax[idx[2]]), y2 = splat(ay[idx[2]]), z2 = splat(az[idx[2]]);
    const v16 x3 = splat(ax[idx[3]]), y3 = splat(ay[idx[3]]), z3 = splat(az[idx[3]]);
    v16 m0 = splat(inf), m1 = m0, m2 = m0, m3 = m0;
    for (int64_t j = 0; j < pb; j += kLanes) {
      const v16 x = load(bx + j), y = load(by + j), z = load(bz + j);
      v16 dx = x0 - x, dy = y0 - y, dz = z0 - z;
      const v16 d0 = dx * dx + dy * dy + dz * dz;
      dx = x1 - x, dy = y1 - y, dz = z1 - z;
      const v16 d1 = dx * dx + dy * dy + dz * dz;
      dx = x2 - x, dy = y2 - y, dz = z2 - z;
      const v16 d2 = dx * dx + dy * dy + dz * dz;
      dx = x3 - x, dy = y3 - y, dz = z3 - z;
      const v16 d3 = dx * dx + dy * dy + dz * dz;
      m0 = vmin(m0, d0), m1 = vmin(m1, d1), m2 = vmin(m2, d2), m3 = vmin(m3, d3);
      store(colmin + j, vmin(load(colmin + j), vmin(vmin(d0, d1), vmin(d2, d3))));
    }
    const v16 m[4] = {m0, m1, m2, m3};
    for (int r = 0; r < 4 && i0 + r < na; ++r) {
      float best = inf;
      for (int k = 0; k < kLanes; ++k) best = std::min(best, m[r][k]);
      sum += best;
    }
  }
  (void)pa;
  return sum;
}

int64_t padded_size(int64_t n) { return (n + kLanes - 1) / kLanes * kLanes; }

void pack_frame(const float* xyz, int64_t n, int64_t padded, float* soa) {
  for (int64_t i = 0; i < padded; ++i)
    for (int k = 0; k < 3; ++k) soa[k * padded + i] = i < n ? xyz[3 * i + k] : kFar;
}
}  // namespace

PackedSequence pack(const SequenceCloud& c) {
  PackedSequence p;
  p.frames = c.frames;
  p.points = c.points;
  p.padded = padded_size(c.points);
  p.soa.resize(static_cast<size_t>(p.frames * 3 * p.padded));
  for (int64_t f = 0; f < c.frames; ++f) pack_frame(c.frame(f), c.points, p.padded, p.soa.data() + f * 3 * p.padded);
  return p;
}

double chamfer_sq(const float* a, int64_t na, int64_t pa, const float* b, int64_t nb, int64_t pb) {
  if (na <= 0 || nb <= 0) throw std::invalid_argument("Chamfer distance of an empty point cloud");
  std::vector<float> colmin(static_cast<size_t>(pb));
  const double rows = chamfer_kernel(a, na, pa, b, pb, colmin.data());
  double cols = 0;
  for (int64_t j = 0; j < nb; ++j) cols += colmin[j];
  return rows / na + cols / nb;
}

double chamfer_sq(const float* a_xyz, int64_t na, const float* b_xyz, int64_t nb) {
  const int64_t pa = padded_size(na), pb = padded_size(nb);
  std::vector<float> a(3 * pa), b(3 * pb);
  pack_frame(a_xyz, na, pa, a.data());
  pack_frame(b_xyz, nb, pb, b.data());
  return chamfer_sq(a.data(), na, pa, b.data(), nb, pb);
}

double chamfer_sq_brute(const float* a, int64_t na, const float* b, int64_t nb) {
  auto one_way = [](const float* p, int64_t np, const float* q, int64_t nq) {
    double sum = 0;
    for (int64_t i = 0; i < np; ++i) {
      double best = std::numeric_limits<double>::infinity();
      for (int64_t j = 0; j < nq; ++j) {
        double d = 0;
        for (int k = 0; k < 3; ++k) {
          const double t = double(p[3 * i + k]) - double(q[3 * j + k]);
          d += t * t;
        }
        best = std::min(best, d);
      }
      sum += best;
    }
    return sum / np;
  };
  return one_way(a, na, b, nb) + one_way(b, nb, a, na);
}

double sequence_chamfer(const PackedSequence& a, const PackedSequence& b) {
  if (a.frames != b.frames) throw std::invalid_argument("sequences have different frame counts");
  if (a.frames == 0) throw std::invalid_argument("sequence without frames");
  std::vector<float> colmin(static_cast<size_t>(b.padded));
  double sum = 0;
  for (int64_t f = 0; f < a.frames; ++f) {
    const double rows = chamfer_kernel(a.frame(f), a.points, a.padded, b.frame(f), b.padded, colmin.data());
    double cols = 0;
    for (int64_t j = 0; j < b.points; ++j) cols += colmin[j];
    sum += rows / a.points + cols / b.points;
  }
  return sum / a.frames;
}

}  // namespace dnf::metrics
