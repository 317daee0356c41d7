// Earth mover's distance between two equal-size point clouds: the mean Euclidean (not squared)
// distance of the best one-to-one matching. The reference code never computes EMD (its
// emd_approx returns zeros); we solve the assignment with the auction algorithm.
#pragma once
#include <cstdint>

#include "common/metrics/chamfer.hpp"

namespace dnf::metrics {

// Auction algorithm with epsilon scaling (Bertsekas): the matching's mean cost is within
// `epsilon` of the optimum (total within n * epsilon). Deterministic. n = |A| = |B|.
double emd_auction(const float* a_xyz, const float* b_xyz, int64_t n, double epsilon = 1e-5);
// Exact assignment (Hungarian / Kuhn-Munkres with potentials), O(n^3): for tests and small n.
double emd_exact(const float* a_xyz, const float* b_xyz, int64_t n);
// Frame-averaged EMD of two sequences of equal frame and point counts (interleaved xyz).
double sequence_emd(const SequenceCloud& a, const SequenceCloud& b, double epsilon = 1e-5);

}  // namespace dnf::metrics
