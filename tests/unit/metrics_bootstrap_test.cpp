// Bootstrap intervals of MMD / COV / 1-NNA: a case with a known answer (the interval of a mean),
// the identity resample equals the plain metrics, copies made by resampling are not free
// matches, and the result does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include <tbb/task_arena.h>

#include "common/metrics/bootstrap.hpp"
#include "common/metrics/set_metrics.hpp"
#include "common/io/random.hpp"

using namespace dnf::metrics;

namespace {
DistanceMatrix symmetric_random(int64_t n, dnf::Rng& rng) {
  DistanceMatrix m{n, n, std::vector<double>(size_t(n * n), 0.0)};
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = i + 1; j < n; ++j) m.d[i * n + j] = m.d[j * n + i] = rng.uniform(0.1, 1.0);
  return m;
}
}  // namespace

TEST(Bootstrap, QuantileInterpolatesBetweenOrderStatistics) {
  std::vector<double> v{4, 1, 3, 2, 5};
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3);
  EXPECT_DOUBLE_EQ(quantile(v, 0.125), 1.5);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5);
}

TEST(Bootstrap, MmdIntervalOfOneSampleIsTheIntervalOfAMean) {
  // One generated sample: MMD is the mean of the references' distances to it, so its bootstrap
  // is the bootstrap of a mean: mean +- 1.96 sd / sqrt(n) (sd over the population, CLT).
  const int64_t n = 400;
  DistanceMatrix sr{1, n, std::vector<double>(n)};
  for (int64_t j = 0; j < n; ++j) sr.d[j] = double(j) / double(n - 1);
  const DistanceMatrix rr{n, n, std::vector<double>(size_t(n * n), 1.0)};
  const DistanceMatrix ss{1, 1, {0.0}};
  double mean = 0, var = 0;
  for (double d : sr.d) mean += d / n;
  for (double d : sr.d) var += (d - mean) * (d - mean) / n;
  const double half = 1.959964 * std::sqrt(var / n);
  BootstrapOptions o;
  o.resamples = 4000;
  const SetIntervals ci = bootstrap_intervals(sr, rr, ss, o);
  EXPECT_NEAR(ci.mmd.lo, mean - half, 0.1 * half);
  EXPECT_NEAR(ci.mmd.hi, mean + half, 0.1 * half);
  EXPECT_EQ(ci.resamples, 4000);
  // With one sample, the only covered reference is the nearest one drawn.
  EXPECT_LE(ci.cov.hi, 5.0 / n);
}

TEST(Bootstrap, IdentityResampleEqualsThePlainMetrics) {
  dnf::Rng rng(3);
  const int64_t ng = 7, nr = 9;
  DistanceMatrix sr{ng, nr, std::vector<double>(size_t(ng * nr))};
  for (auto& d : sr.d) d = rng.uniform(0.1, 1.0);
  const DistanceMatrix rr = symmetric_random(nr, rng), ss = symmetric_random(ng, rng);
  std::vector<int64_t> gi(ng), ri(nr);
  std::iota(gi.begin(), gi.end(), 0);
  std::iota(ri.begin(), ri.end(), 0);
  const ResampledMetrics m = resampled_metrics(sr, rr, ss, gi, ri);
  const MmdCov mc = mmd_cov(sr);
  EXPECT_DOUBLE_EQ(m.mmd, mc.mmd);
  EXPECT_DOUBLE_EQ(m.cov, mc.cov);
  EXPECT_DOUBLE_EQ(m.nna, one_nna(rr, ss, sr).accuracy);
}

TEST(Bootstrap, CopiesOfAnItemAreNotItsNeighbour) {
  // Two references far apart, one sample next to reference 0. Drawing reference 1 twice must not
  // make the copies each other's nearest neighbour (distance 0, same label).
  const DistanceMatrix sr{1, 2, {0.1, 5.0}};
  const DistanceMatrix rr{2, 2, {0, 4.0, 4.0, 0}};
  const DistanceMatrix ss{1, 1, {0.0}};
  const ResampledMetrics m = resampled_metrics(sr, rr, ss, {0}, {1, 1});
  // Each copy of reference 1: nearest is the sample (5.0 < no other), wrong label -> 0;
  // the sample's nearest is reference 1 (5.0), wrong label -> 0.
  EXPECT_DOUBLE_EQ(m.nna, 0.0);
  EXPECT_DOUBLE_EQ(m.mmd, 5.0);
  EXPECT_DOUBLE_EQ(m.cov, 1.0);  // the sample covers reference 1, both draws of it count
}

TEST(Bootstrap, SameIntervalsForAnyThreadCount) {
  dnf::Rng rng(5);
  const int64_t ng = 12, nr = 10;
  DistanceMatrix sr{ng, nr, std::vector<double>(size_t(ng * nr))};
  for (auto& d : sr.d) d = rng.uniform(0.1, 1.0);
  const DistanceMatrix rr = symmetric_random(nr, rng), ss = symmetric_random(ng, rng);
  BootstrapOptions o;
  o.resamples = 300;
  o.seed = 9;
  SetIntervals one, two;
  tbb::task_arena(1).execute([&] { one = bootstrap_intervals(sr, rr, ss, o); });
  tbb::task_arena(2).execute([&] { two = bootstrap_intervals(sr, rr, ss, o); });
  EXPECT_EQ(one.mmd.lo, two.mmd.lo);
  EXPECT_EQ(one.nna.hi, two.nna.hi);
  EXPECT_EQ(one.cov.lo, two.cov.lo);
  EXPECT_LT(one.mmd.lo, one.mmd.hi);
  const ResampledMetrics all = resampled_metrics(sr, rr, ss, [&] { std::vector<int64_t> v(ng); std::iota(v.begin(), v.end(), 0); return v; }(),
                                                 [&] { std::vector<int64_t> v(nr); std::iota(v.begin(), v.end(), 0); return v; }());
  EXPECT_LE(one.nna.lo, all.nna + 1e-12);
  EXPECT_GE(one.nna.hi, all.nna - 1e-12);
}
