// Squared-L2 Chamfer distance between point clouds and between sequences of point clouds
// (docs/stages.md, evaluate): CD(A, B) = mean_a min_b |a - b|^2 + mean_b min_a |a - b|^2 (the sum of the two
// directional means, as the reference's distChamfer: dl.mean + dr.mean).
#pragma once
#include <cstdint>
#include <vector>

#include "common/metrics/point_cloud.hpp"

namespace dnf::metrics {

// A sequence laid out for the blocked kernel: per frame x[], y[], z[] (structure of arrays),
// each padded to a multiple of 16 with far-away points that never win a minimum.
struct PackedSequence {
  int64_t frames = 0, points = 0, padded = 0;
  std::vector<float> soa;  // (F, 3, padded)
  const float* frame(int64_t f) const { return soa.data() + f * 3 * padded; }
};
PackedSequence pack(const SequenceCloud& c);

// Both directions in one pass over the |A| x |B| distances, 4 rows at a time, SIMD over B
// (AVX-512 / AVX2 / SSE picked at run time). Single-threaded; callers parallelise over pairs.
double chamfer_sq(const float* a_soa, int64_t na, int64_t pa, const float* b_soa, int64_t nb, int64_t pb);
// Convenience for interleaved xyz clouds (packs both first).
double chamfer_sq(const float* a_xyz, int64_t na, const float* b_xyz, int64_t nb);
// The definition itself in double precision, O(|A||B|): the reference the tests compare to.
double chamfer_sq_brute(const float* a_xyz, int64_t na, const float* b_xyz, int64_t nb);

// Frame-averaged Chamfer between two sequences with the same number of frames.
double sequence_chamfer(const PackedSequence& a, const PackedSequence& b);

}  // namespace dnf::metrics
