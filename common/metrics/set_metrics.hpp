// Distribution metrics between a set of generated sequences and a set of reference sequences
// (docs/stages.md, evaluate): MMD, COV and 1-NNA over a sequence distance (frame-averaged Chamfer or EMD).
//
// Ties (distances compared exactly, as doubles):
// - COV: a sample whose nearest references tie covers the lowest-index one (argmin, as the
//   reference's torch.min).
// - 1-NNA: an item whose nearest neighbours (leave-one-out) tie counts as the fraction of the
//   tied neighbours that carry its own label (the expected accuracy of a random tie break).
//   So a set of n identical sequences against another n copies gives (n-1)/(2n-1) ~ 50%, while
//   a generated set that copies the references exactly (each item's unique nearest neighbour
//   is its copy in the other set) gives 0%: the memorisation signature.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "common/metrics/chamfer.hpp"

namespace dnf::metrics {

struct DistanceMatrix {
  int64_t rows = 0, cols = 0;
  std::vector<double> d;  // (rows, cols)
  double operator()(int64_t i, int64_t j) const { return d[i * cols + j]; }
};

// dist(i, j) for every pair, in parallel over pairs (TBB; deterministic: every entry is
// computed on its own). symmetric: rows == cols and only i < j is computed (diagonal 0).
DistanceMatrix pairwise(int64_t rows, int64_t cols, const std::function<double(int64_t, int64_t)>& dist,
                        bool symmetric, const std::function<void(int64_t, int64_t)>& progress = {});

struct MmdCov {
  double mmd = 0;                     // mean over references of the distance to the nearest sample
  double cov = 0;                     // fraction of references that are some sample's nearest
  int64_t covered = 0;
  std::vector<int64_t> nearest_reference;  // per sample (argmin over references)
  std::vector<double> nearest_reference_distance;
  std::vector<int64_t> nearest_sample;     // per reference
};
// sample_ref: rows = samples, cols = references.
MmdCov mmd_cov(const DistanceMatrix& sample_ref);

struct OneNna {
  double accuracy = 0;            // over references and samples together (ideal 0.5)
  double accuracy_reference = 0;  // over references only
  double accuracy_sample = 0;     // over samples only
  int64_t tied_items = 0;         // items whose nearest neighbour was a tie
};
// rr: references x references, ss: samples x samples (both symmetric), sr: samples x references.
OneNna one_nna(const DistanceMatrix& rr, const DistanceMatrix& ss, const DistanceMatrix& sr);

}  // namespace dnf::metrics
