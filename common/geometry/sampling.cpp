// Area-weighted surface sampling and per-frame evaluation (see sampling.hpp).
#include "common/geometry/sampling.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "common/io/error.hpp"

namespace dnf::geometry {
namespace {

Vec3d vertex(const float* p, int32_t i) { return {p[3 * i], p[3 * i + 1], p[3 * i + 2]}; }
Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3d& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

}  // namespace

OffsetDistribution parse_offset_distribution(const std::string& name) {
  if (name == "gaussian") return OffsetDistribution::Gaussian;
  if (name == "uniform") return OffsetDistribution::Uniform;
  throw UsageError("--offset-dist " + name + ": unknown distribution", "use gaussian or uniform");
}

std::string to_string(OffsetDistribution d) { return d == OffsetDistribution::Gaussian ? "gaussian" : "uniform"; }

double triangle_area(const float* positions, const Tri& t) {
  const Vec3d a = vertex(positions, t[0]);
  return 0.5 * norm(cross(sub(vertex(positions, t[1]), a), sub(vertex(positions, t[2]), a)));
}

std::vector<Vec3d> face_normals(const float* positions, const std::vector<Tri>& faces) {
  std::vector<Vec3d> n(faces.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces.size(), 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3d a = vertex(positions, faces[i][0]);
      const Vec3d c = cross(sub(vertex(positions, faces[i][1]), a), sub(vertex(positions, faces[i][2]), a));
      const double len = norm(c);
      n[i] = len > 0 ? Vec3d{c[0] / len, c[1] / len, c[2] / len} : Vec3d{0, 0, 0};
    }
  });
  return n;
}

AreaSampler::AreaSampler(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                         const std::string& where) {
  cdf_.resize(faces.size());
  double sum = 0;
  for (size_t i = 0; i < faces.size(); ++i) {
    for (int32_t k : faces[i])
      if (k < 0 || k >= num_vertices) throw InputError("face " + std::to_string(i) + " has a bad vertex index", where);
    sum += triangle_area(positions, faces[i]);
    cdf_[i] = sum;
  }
  total_ = sum;
  if (!(total_ > 0) || !std::isfinite(total_)) throw InputError("mesh has no surface area to sample", where);
}

int32_t AreaSampler::sample(Rng& rng, std::array<float, 3>& bary) const {
  const double x = rng.uniform() * total_;
  auto it = std::upper_bound(cdf_.begin(), cdf_.end(), x);
  if (it == cdf_.end()) --it;  // x rounding up to total_
  // Uniform in the triangle (Osada et al.): sqrt of the first number spreads points evenly.
  const double s = std::sqrt(rng.uniform()), r2 = rng.uniform();
  bary = {static_cast<float>(1.0 - s), static_cast<float>(s * (1.0 - r2)), 0.f};
  bary[2] = 1.f - bary[0] - bary[1];
  if (bary[2] < 0.f) bary[2] = 0.f;
  return static_cast<int32_t>(it - cdf_.begin());
}

SurfaceSamples sample_surface(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                              const SurfaceSampling& opts, uint64_t seed, const std::string& where) {
  if (opts.count < 0) throw UsageError("sample count must not be negative");
  if (!(opts.surface_fraction >= 0 && opts.surface_fraction <= 1))
    throw UsageError("surface_fraction must be in [0, 1]");
  if (!(opts.sigma >= 0) || !std::isfinite(opts.sigma)) throw UsageError("--offset-sigma must be >= 0");
  const AreaSampler sampler(positions, num_vertices, faces, where);
  SurfaceSamples s;
  const int64_t n = opts.count;
  s.tri_ids.resize(n);
  s.bary.resize(n * 3);
  s.offsets.assign(n, 0.f);
  const int64_t on_surface = std::llround(static_cast<double>(n) * opts.surface_fraction);
  const int64_t chunks = (n + kSampleChunk - 1) / kSampleChunk;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, chunks, 1), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t c = r.begin(); c != r.end(); ++c) {
      Rng rng(derive_seed(seed, 1, static_cast<uint64_t>(c)));
      for (int64_t i = c * kSampleChunk; i < std::min(n, (c + 1) * kSampleChunk); ++i) {
        std::array<float, 3> b;
        s.tri_ids[i] = sampler.sample(rng, b);
        std::copy(b.begin(), b.end(), s.bary.begin() + 3 * i);
        if (i >= on_surface)
          s.offsets[i] = static_cast<float>(opts.distribution == OffsetDistribution::Gaussian
                                                ? opts.sigma * rng.normal()
                                                : rng.uniform(-opts.sigma, opts.sigma));
      }
    }
  });
  return s;
}

void evaluate_samples(const float* positions, const std::vector<Tri>& faces, const SurfaceSamples& s, float* out) {
  const int64_t n = s.size();
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 4096), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t i = r.begin(); i != r.end(); ++i) {
      const Tri& t = faces[s.tri_ids[i]];
      const Vec3d a = vertex(positions, t[0]), b = vertex(positions, t[1]), c = vertex(positions, t[2]);
      const double b0 = s.bary[3 * i], b1 = s.bary[3 * i + 1], b2 = s.bary[3 * i + 2];
      const Vec3d nrm = cross(sub(b, a), sub(c, a));
      const double len = norm(nrm);
      const double k = len > 0 ? s.offsets[i] / len : 0.0;
      for (int d = 0; d < 3; ++d)
        out[3 * i + d] = static_cast<float>(b0 * a[d] + b1 * b[d] + b2 * c[d] + k * nrm[d]);
    }
  });
}

}  // namespace dnf::geometry
