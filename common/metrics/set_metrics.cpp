// MMD / COV / 1-NNA (see set_metrics.hpp for the definitions and the tie rules).
#include "common/metrics/set_metrics.hpp"

#include <atomic>
#include <limits>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace dnf::metrics {

DistanceMatrix pairwise(int64_t rows, int64_t cols, const std::function<double(int64_t, int64_t)>& dist,
                        bool symmetric, const std::function<void(int64_t, int64_t)>& progress) {
  if (symmetric && rows != cols) throw std::invalid_argument("symmetric distance matrix must be square");
  DistanceMatrix m;
  m.rows = rows;
  m.cols = cols;
  m.d.assign(static_cast<size_t>(rows * cols), 0.0);
  std::vector<std::pair<int64_t, int64_t>> pairs;
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t j = symmetric ? i + 1 : 0; j < cols; ++j) pairs.emplace_back(i, j);
  std::atomic<int64_t> done{0};
  const int64_t total = static_cast<int64_t>(pairs.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pairs.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      const auto [i, j] = pairs[k];
      const double v = dist(i, j);
      m.d[i * cols + j] = v;
      if (symmetric) m.d[j * cols + i] = v;
    }
    const int64_t now = done += static_cast<int64_t>(r.size());
    if (progress) progress(now, total);
  });
  return m;
}

MmdCov mmd_cov(const DistanceMatrix& sr) {
  if (sr.rows == 0 || sr.cols == 0) throw std::invalid_argument("MMD/COV need at least one sample and reference");
  MmdCov out;
  out.nearest_reference.resize(sr.rows);
  out.nearest_reference_distance.resize(sr.rows);
  std::vector<char> covered(sr.cols, 0);
  for (int64_t i = 0; i < sr.rows; ++i) {
    int64_t best = 0;
    for (int64_t j = 1; j < sr.cols; ++j)
      if (sr(i, j) < sr(i, best)) best = j;
    out.nearest_reference[i] = best;
    out.nearest_reference_distance[i] = sr(i, best);
    covered[best] = 1;
  }
  out.nearest_sample.resize(sr.cols);
  double sum = 0;
  for (int64_t j = 0; j < sr.cols; ++j) {
    int64_t best = 0;
    for (int64_t i = 1; i < sr.rows; ++i)
      if (sr(i, j) < sr(best, j)) best = i;
    out.nearest_sample[j] = best;
    sum += sr(best, j);
    out.covered += covered[j];
  }
  out.mmd = sum / sr.cols;
  out.cov = static_cast<double>(out.covered) / sr.cols;
  return out;
}

OneNna one_nna(const DistanceMatrix& rr, const DistanceMatrix& ss, const DistanceMatrix& sr) {
  const int64_t nr = rr.rows, ns = ss.rows;
  if (rr.cols != nr || ss.cols != ns || sr.rows != ns || sr.cols != nr)
    throw std::invalid_argument("1-NNA: inconsistent distance matrix shapes");
  if (nr + ns < 2) throw std::invalid_argument("1-NNA needs at least two sequences");
  // Union index: references 0..nr-1 (label 0), samples nr..nr+ns-1 (label 1).
  auto dist = [&](int64_t a, int64_t b) {
    if (a < nr && b < nr) return rr(a, b);
    if (a >= nr && b >= nr) return ss(a - nr, b - nr);
    if (a < nr) return sr(b - nr, a);
    return sr(a - nr, b);
  };
  OneNna out;
  double correct_r = 0, correct_s = 0;
  const int64_t n = nr + ns;
  for (int64_t a = 0; a < n; ++a) {
    double best = std::numeric_limits<double>::infinity();
    int64_t same = 0, tied = 0;
    const bool label = a >= nr;
    for (int64_t b = 0; b < n; ++b) {
      if (b == a) continue;
      const double d = dist(a, b);
      if (d < best) {
        best = d;
        tied = 0;
        same = 0;
      }
      if (d == best) {
        ++tied;
        same += (b >= nr) == label;
      }
    }
    if (tied > 1) ++out.tied_items;
    const double c = tied > 0 ? static_cast<double>(same) / tied : 0.0;
    (label ? correct_s : correct_r) += c;
  }
  out.accuracy = (correct_r + correct_s) / n;
  out.accuracy_reference = nr > 0 ? correct_r / nr : 0.0;
  out.accuracy_sample = ns > 0 ? correct_s / ns : 0.0;
  return out;
}

}  // namespace dnf::metrics
