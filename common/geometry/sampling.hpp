// Area-weighted surface sampling stored as (triangle id, barycentrics, normal offset), and the
// evaluation of such samples on any frame of a fixed-topology sequence (docs/formats.md, training samples).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/formats/samples.hpp"
#include "common/io/random.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

using Vec3d = std::array<double, 3>;

enum class OffsetDistribution { Gaussian, Uniform };
OffsetDistribution parse_offset_distribution(const std::string& name);  // "gaussian" | "uniform"
std::string to_string(OffsetDistribution d);

struct SurfaceSampling {
  int64_t count = 0;
  double surface_fraction = 0.5;  // the first round(count * fraction) samples have offset 0
  OffsetDistribution distribution = OffsetDistribution::Gaussian;
  double sigma = 0.002;  // Gaussian: standard deviation; uniform: half-width of [-sigma, sigma]
};

using formats::SurfaceSamples;  // (triangle, barycentrics, offset) per sample

// Picks triangles with probability proportional to area and points uniformly inside them.
// `positions`: (V, 3). Zero-area triangles are never picked.
class AreaSampler {
 public:
  AreaSampler(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces, const std::string& where);
  // Returns the triangle and writes its barycentrics.
  int32_t sample(Rng& rng, std::array<float, 3>& bary) const;
  double total_area() const { return total_; }

 private:
  std::vector<double> cdf_;  // running sum of triangle areas
  double total_ = 0;
};

// Deterministic for a seed whatever the thread count: samples are drawn in fixed-size chunks,
// each from its own stream derive_seed(seed, stream, chunk).
inline constexpr int64_t kSampleChunk = 4096;
SurfaceSamples sample_surface(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                              const SurfaceSampling& opts, uint64_t seed, const std::string& where);

// Unit normals ((b - a) x (c - a) normalised) of every triangle; zero for degenerate ones.
std::vector<Vec3d> face_normals(const float* positions, const std::vector<Tri>& faces);
double triangle_area(const float* positions, const Tri& t);

// out (N, 3): sum_k bary_k * v_k + offset * n, with this frame's vertices and unit normal
// (a triangle that is degenerate in this frame contributes its barycentric point only).
void evaluate_samples(const float* positions, const std::vector<Tri>& faces, const SurfaceSamples& s, float* out);

}  // namespace dnf::geometry
