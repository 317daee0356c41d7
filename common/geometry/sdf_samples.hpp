// Signed-distance training samples of a shape (written as dnf.sdf-samples by common/formats):
// points uniform in [-1, 1]^3 and near the surface, each with the signed distance at that point.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/geometry/distance.hpp"
#include "common/formats/samples.hpp"
#include "common/geometry/winding.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

using formats::SdfSamples;
using formats::kNearSample;
using formats::kUniformSample;

struct SdfSampling {
  int64_t uniform = 0;      // points uniform in [-1, 1]^3
  int64_t near = 0;         // points within near_dist of the surface
  double near_dist = 0.02;  // near points = surface point + near_dist * (uniform in the unit ball)
};


// Exact signed distance to a mesh: CGAL distance, sign from the fast winding number.
class SignedDistance {
 public:
  SignedDistance(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces);
  explicit SignedDistance(const Mesh& m)
      : SignedDistance(m.vertices.empty() ? nullptr : m.vertices[0].data(), m.num_vertices(), m.faces) {}
  double operator()(const std::array<double, 3>& p, int32_t hint_triangle = -1) const;
  const MeshDistance& distance() const { return distance_; }
  const WindingNumber& winding() const { return winding_; }

 private:
  MeshDistance distance_;
  WindingNumber winding_;
};

using ProgressFn = std::function<void(int64_t done, int64_t total)>;

// Deterministic for a seed whatever the thread count (fixed chunks with derived streams).
SdfSamples sample_sdf(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                      const SignedDistance& sd, const SdfSampling& opts, uint64_t seed, const std::string& where,
                      const ProgressFn& progress = {});

}  // namespace dnf::geometry
