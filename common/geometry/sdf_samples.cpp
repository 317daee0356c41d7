// Uniform and near-surface signed-distance samples (see sdf_samples.hpp).
#include "common/geometry/sdf_samples.hpp"

#include <atomic>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "common/io/random.hpp"
#include "common/geometry/sampling.hpp"
#include "common/io/error.hpp"

namespace dnf::geometry {

SignedDistance::SignedDistance(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces)
    : distance_(positions, num_vertices, faces), winding_(positions, num_vertices, faces) {}

double SignedDistance::operator()(const std::array<double, 3>& p, int32_t hint_triangle) const {
  const double d = distance_.distance(p, hint_triangle);
  return winding_.inside(p) ? -d : d;
}

SdfSamples sample_sdf(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                      const SignedDistance& sd, const SdfSampling& opts, uint64_t seed, const std::string& where,
                      const ProgressFn& progress) {
  if (opts.uniform < 0 || opts.near < 0) throw UsageError("sample counts must not be negative");
  if (!(opts.near_dist > 0) || !std::isfinite(opts.near_dist)) throw UsageError("--near-dist must be positive");
  const AreaSampler sampler(positions, num_vertices, faces, where);
  const int64_t n = opts.uniform + opts.near;
  SdfSamples s;
  s.points.resize(n * 3);
  s.sdf.resize(n);
  s.kind.resize(n);
  // Chunks never straddle the two kinds, so each kind's points depend only on its own count.
  const int64_t uniform_chunks = (opts.uniform + kSampleChunk - 1) / kSampleChunk;
  const int64_t near_chunks = (opts.near + kSampleChunk - 1) / kSampleChunk;
  std::atomic<int64_t> done{0};
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, uniform_chunks + near_chunks, 1), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t c = r.begin(); c != r.end(); ++c) {
      const bool is_uniform = c < uniform_chunks;
      const int64_t local = is_uniform ? c : c - uniform_chunks;
      Rng rng(derive_seed(seed, is_uniform ? 2 : 3, static_cast<uint64_t>(local)));
      const int64_t first = local * kSampleChunk;
      const int64_t last = std::min(is_uniform ? opts.uniform : opts.near, first + kSampleChunk);
      for (int64_t j = first; j < last; ++j) {
        const int64_t i = is_uniform ? j : opts.uniform + j;
        std::array<double, 3> p;
        int32_t hint = -1;  // near points: the triangle they were drawn from
        if (is_uniform) {
          for (auto& x : p) x = rng.uniform(-1.0, 1.0);
        } else {
          std::array<float, 3> b;
          hint = sampler.sample(rng, b);
          const Tri& t = faces[hint];
          std::array<double, 3> u;
          do {  // uniform in the unit ball by rejection: the distance to the surface stays <= near_dist
            for (auto& x : u) x = rng.uniform(-1.0, 1.0);
          } while (u[0] * u[0] + u[1] * u[1] + u[2] * u[2] > 1.0);
          for (int d = 0; d < 3; ++d)
            p[d] = b[0] * positions[3 * t[0] + d] + b[1] * positions[3 * t[1] + d] + b[2] * positions[3 * t[2] + d] +
                   opts.near_dist * u[d];
        }
        // Store the float point and the distance at that float point (no rounding mismatch).
        for (int d = 0; d < 3; ++d) {
          s.points[3 * i + d] = static_cast<float>(p[d]);
          p[d] = s.points[3 * i + d];
        }
        s.sdf[i] = static_cast<float>(sd(p, hint));
        s.kind[i] = is_uniform ? kUniformSample : kNearSample;
      }
      const int64_t now = done += last - first;
      if (progress) progress(now, n);
    }
  });
  return s;
}

}  // namespace dnf::geometry
