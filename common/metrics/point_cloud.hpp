// Point clouds for the evaluation metrics (docs/stages.md, evaluate): area-weighted surface samples of every frame
// of a mesh sequence, and the per-sequence normalisation the metrics are computed in.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::metrics {

// derive_seed(a, b) (common/io/random.hpp): per-sequence and per-frame sampling seeds.
uint64_t mix_seed(uint64_t a, uint64_t b);
// FNV-1a over a sequence's positions and faces: identical meshes get identical samples.
uint64_t content_hash(const MeshSequence& s);

// The points of every frame of one sequence: xyz (F, N, 3).
struct SequenceCloud {
  int64_t frames = 0, points = 0;
  std::vector<float> xyz;
  const float* frame(int64_t f) const { return xyz.data() + f * points * 3; }
  float* frame(int64_t f) { return xyz.data() + f * points * 3; }
};

// n points uniformly by area on the triangles (vertices: nv x 3), through geometry::AreaSampler.
// Throws InputError when the mesh has no area.
void sample_surface(const float* vertices, int64_t nv, const std::vector<Tri>& faces, int64_t n, uint64_t seed,
                    float* out);
// n points per frame on frames [0, frames) (frames <= 0: all), each frame sampled by its own area
// with a per-frame seed derived from `seed`.
SequenceCloud sample_sequence(const MeshSequence& s, int64_t n, uint64_t seed, int64_t frames = 0);

// docs/stages.md, evaluate: every frame centred at its own mean, then one scale for the whole sequence so the
// largest |coordinate| over all frames is `target` (0.95). Returns what was applied.
struct CloudNormalization {
  std::vector<std::array<double, 3>> centers;  // per frame
  double scale = 1.0;                          // normalised = (p - center) * scale
};
CloudNormalization normalize_sequence(SequenceCloud& c, double target = 0.95);

}  // namespace dnf::metrics
