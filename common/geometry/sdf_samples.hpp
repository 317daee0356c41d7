// Signed-distance training samples of a shape (dnf.sdf-samples, SPEC.md section 1): points uniform
// in [-1, 1]^3 and points near the surface, each with the signed distance at exactly that point.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/geometry/distance.hpp"
#include "common/geometry/normalize.hpp"
#include "common/geometry/winding.hpp"
#include "common/io/h5.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

inline constexpr const char* kSdfSamplesFormat = "dnf.sdf-samples";
inline constexpr int kSdfSamplesMajor = 1;

enum SampleKind : uint8_t { kUniformSample = 0, kNearSample = 1 };

struct SdfSampling {
  int64_t uniform = 0;      // points uniform in [-1, 1]^3
  int64_t near = 0;         // points within near_dist of the surface
  double near_dist = 0.02;  // near points = surface point + near_dist * (uniform in the unit ball)
};

struct SdfSamples {
  std::vector<float> points;  // (N, 3), uniform ones first
  std::vector<float> sdf;     // (N), negative inside
  std::vector<uint8_t> kind;  // (N), SampleKind
  int64_t size() const { return static_cast<int64_t>(sdf.size()); }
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

// Root attributes `name`, `normalization_translation`, `normalization_scale`, `resolution`,
// `near_dist`, `uniform_count`, `near_count` and the three datasets.
void write_sdf_samples(h5::Writer& w, const SdfSamples& s, const std::string& name, const Normalization& n,
                       int resolution, const SdfSampling& opts);

// Reader for the stages that train on these samples: checks format, shapes, finite values, kinds.
struct SdfSamplesFile {
  std::string name;
  Normalization normalization;
  int resolution = 0;
  SdfSamples samples;
};
SdfSamplesFile read_sdf_samples(const h5::Reader& r);
SdfSamplesFile read_sdf_samples(const std::string& path);

}  // namespace dnf::geometry
