// Bootstrap confidence intervals of the set metrics (MMD, COV, 1-NNA): the generated and the
// reference sets are resampled with replacement, independently, and each metric is recomputed
// on the resampled sets from the distance matrices already computed (no new distances).
//
// Duplicates a resample creates are handled as the metric would see distinct draws of the same
// sequence, never as a free match:
// - MMD: mean over the resampled references of the distance to the nearest resampled sample.
// - COV: a resampled sample covers the original reference nearest to it among the resampled
//   ones; COV = fraction of the resampled references whose original is covered.
// - 1-NNA: an item's leave-one-out nearest neighbour skips every copy of itself (copies are the
//   same sequence, so they would be a zero-distance neighbour of its own label); ties count as
//   the fraction sharing the item's label, as in one_nna.
// Intervals are percentile intervals; with n references COV and 1-NNA move in steps of 1/n
// and 1/(n_r + n_g), so small sets give wide intervals.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/metrics/set_metrics.hpp"

namespace dnf::metrics {

struct Interval {
  double lo = 0, hi = 0;
};

struct BootstrapOptions {
  int64_t resamples = 1000;
  double level = 0.95;
  uint64_t seed = 1;
};

struct SetIntervals {
  Interval mmd, cov, nna;
  int64_t resamples = 0;
  double level = 0;
};

// The metrics of one resample given as index lists into the samples (rows of sr) and the
// references (columns of sr); exposed for tests.
struct ResampledMetrics {
  double mmd = 0, cov = 0, nna = 0;
};
ResampledMetrics resampled_metrics(const DistanceMatrix& sr, const DistanceMatrix& rr, const DistanceMatrix& ss,
                                   const std::vector<int64_t>& samples, const std::vector<int64_t>& references);

// Percentile intervals over `resamples` resamples; deterministic for a seed (resample b draws
// from derive_seed(seed, "bootstrap", b)), the same for any thread count.
SetIntervals bootstrap_intervals(const DistanceMatrix& sr, const DistanceMatrix& rr, const DistanceMatrix& ss,
                                 const BootstrapOptions& opt);

// The q-quantile (0..1) of values, linear between order statistics (values is reordered).
double quantile(std::vector<double>& values, double q);

}  // namespace dnf::metrics
