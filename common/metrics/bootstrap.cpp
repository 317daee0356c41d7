// Bootstrap intervals of the set metrics (see bootstrap.hpp).
#include "common/metrics/bootstrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "common/io/random.hpp"

namespace dnf::metrics {

double quantile(std::vector<double>& v, double q) {
  if (v.empty()) throw std::invalid_argument("quantile of an empty set");
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

ResampledMetrics resampled_metrics(const DistanceMatrix& sr, const DistanceMatrix& rr, const DistanceMatrix& ss,
                                   const std::vector<int64_t>& gi, const std::vector<int64_t>& ri) {
  const int64_t ng = static_cast<int64_t>(gi.size()), nr = static_cast<int64_t>(ri.size());
  if (ng == 0 || nr == 0) throw std::invalid_argument("resample of an empty set");
  ResampledMetrics m;
  // MMD: each resampled reference to its nearest resampled sample.
  double sum = 0;
  for (int64_t r : ri) {
    double best = std::numeric_limits<double>::infinity();
    for (int64_t g : gi) best = std::min(best, sr(g, r));
    sum += best;
  }
  m.mmd = sum / double(nr);
  // COV: the original reference nearest to each resampled sample, lowest original index on ties.
  std::vector<char> covered(static_cast<size_t>(sr.cols), 0);
  for (int64_t g : gi) {
    int64_t best = -1;
    for (int64_t r : ri)
      if (best < 0 || sr(g, r) < sr(g, best) || (sr(g, r) == sr(g, best) && r < best)) best = r;
    covered[static_cast<size_t>(best)] = 1;
  }
  int64_t n_cov = 0;
  for (int64_t r : ri) n_cov += covered[static_cast<size_t>(r)];
  m.cov = double(n_cov) / double(nr);
  // 1-NNA over the union (references label 0, samples label 1), copies of an item skipped.
  const int64_t n = nr + ng;
  auto origin = [&](int64_t a) { return a < nr ? ri[a] : gi[a - nr]; };
  auto dist = [&](int64_t a, int64_t b) {
    const int64_t oa = origin(a), ob = origin(b);
    if (a < nr && b < nr) return rr(oa, ob);
    if (a >= nr && b >= nr) return ss(oa, ob);
    return a < nr ? sr(ob, oa) : sr(oa, ob);
  };
  double correct = 0;
  for (int64_t a = 0; a < n; ++a) {
    const bool label = a >= nr;
    double best = std::numeric_limits<double>::infinity();
    int64_t tied = 0, same = 0;
    for (int64_t b = 0; b < n; ++b) {
      if ((b >= nr) == label && origin(b) == origin(a)) continue;  // itself or a copy of itself
      const double d = dist(a, b);
      if (d < best) {
        best = d;
        tied = same = 0;
      }
      if (d == best) {
        ++tied;
        same += (b >= nr) == label;
      }
    }
    correct += tied > 0 ? double(same) / double(tied) : 0.0;
  }
  m.nna = correct / double(n);
  return m;
}

SetIntervals bootstrap_intervals(const DistanceMatrix& sr, const DistanceMatrix& rr, const DistanceMatrix& ss,
                                 const BootstrapOptions& opt) {
  if (opt.resamples < 1) throw std::invalid_argument("bootstrap needs at least one resample");
  if (!(opt.level > 0 && opt.level < 1)) throw std::invalid_argument("bootstrap level must lie in (0, 1)");
  const int64_t B = opt.resamples, ng = sr.rows, nr = sr.cols;
  std::vector<double> mmd(B), cov(B), nna(B);
  tbb::parallel_for(int64_t(0), B, [&](int64_t b) {
    Rng rng(derive_seed(opt.seed, stream_id("bootstrap"), static_cast<uint64_t>(b)));
    std::vector<int64_t> gi(ng), ri(nr);
    for (auto& g : gi) g = static_cast<int64_t>(rng.below(ng));
    for (auto& r : ri) r = static_cast<int64_t>(rng.below(nr));
    const ResampledMetrics m = resampled_metrics(sr, rr, ss, gi, ri);
    mmd[b] = m.mmd;
    cov[b] = m.cov;
    nna[b] = m.nna;
  });
  const double a = (1 - opt.level) / 2;
  SetIntervals out;
  out.mmd = {quantile(mmd, a), quantile(mmd, 1 - a)};
  out.cov = {quantile(cov, a), quantile(cov, 1 - a)};
  out.nna = {quantile(nna, a), quantile(nna, 1 - a)};
  out.resamples = B;
  out.level = opt.level;
  return out;
}

}  // namespace dnf::metrics
