// Auction and Hungarian solvers for the point-cloud EMD (see emd.hpp).
#include "common/metrics/emd.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dnf::metrics {

namespace {
std::vector<float> cost_matrix(const float* a, const float* b, int64_t n, float* max_cost) {
  std::vector<float> c(static_cast<size_t>(n * n));
  float mx = 0;
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < n; ++j) {
      const float dx = a[3 * i] - b[3 * j], dy = a[3 * i + 1] - b[3 * j + 1], dz = a[3 * i + 2] - b[3 * j + 2];
      const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
      c[i * n + j] = d;
      mx = std::max(mx, d);
    }
  *max_cost = mx;
  return c;
}
}  // namespace

double emd_auction(const float* a, const float* b, int64_t n, double epsilon) {
  if (n <= 0) throw std::invalid_argument("EMD of empty point clouds");
  if (n == 1) {
    float mx;
    return cost_matrix(a, b, 1, &mx)[0];
  }
  float max_cost;
  const std::vector<float> c = cost_matrix(a, b, n, &max_cost);
  std::vector<double> price(n, 0.0);
  std::vector<int64_t> owner(n), assigned(n);
  double eps = std::max(static_cast<double>(max_cost) / 4.0, epsilon);
  for (;;) {
    std::fill(owner.begin(), owner.end(), -1);
    std::fill(assigned.begin(), assigned.end(), -1);
    std::deque<int64_t> unassigned;
    for (int64_t i = 0; i < n; ++i) unassigned.push_back(i);
    while (!unassigned.empty()) {
      const int64_t i = unassigned.front();
      unassigned.pop_front();
      // Best and second-best value -c_ij - p_j.
      const float* row = c.data() + i * n;
      double v1 = -std::numeric_limits<double>::infinity(), v2 = v1;
      int64_t j1 = 0;
      for (int64_t j = 0; j < n; ++j) {
        const double v = -static_cast<double>(row[j]) - price[j];
        if (v > v1) {
          v2 = v1;
          v1 = v;
          j1 = j;
        } else if (v > v2) {
          v2 = v;
        }
      }
      price[j1] += (v1 - v2) + eps;
      if (owner[j1] >= 0) {
        assigned[owner[j1]] = -1;
        unassigned.push_back(owner[j1]);
      }
      owner[j1] = i;
      assigned[i] = j1;
    }
    if (eps <= epsilon) break;
    eps = std::max(eps / 5.0, epsilon);
  }
  double total = 0;
  for (int64_t i = 0; i < n; ++i) total += c[i * n + assigned[i]];
  return total / n;
}

double emd_exact(const float* a, const float* b, int64_t n) {
  if (n <= 0) throw std::invalid_argument("EMD of empty point clouds");
  auto cost = [&](int64_t i, int64_t j) {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double t = double(a[3 * i + k]) - double(b[3 * j + k]);
      d += t * t;
    }
    return std::sqrt(d);
  };
  // 1-based potentials formulation (rows = A, columns = B).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int64_t> p(n + 1, 0), way(n + 1, 0);
  for (int64_t i = 1; i <= n; ++i) {
    p[0] = i;
    int64_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int64_t i0 = p[j0];
      double delta = inf;
      int64_t j1 = 0;
      for (int64_t j = 1; j <= n; ++j)
        if (!used[j]) {
          const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
          if (cur < minv[j]) {
            minv[j] = cur;
            way[j] = j0;
          }
          if (minv[j] < delta) {
            delta = minv[j];
            j1 = j;
          }
        }
      for (int64_t j = 0; j <= n; ++j)
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int64_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  double total = 0;
  for (int64_t j = 1; j <= n; ++j) total += cost(p[j] - 1, j - 1);
  return total / n;
}

double sequence_emd(const SequenceCloud& a, const SequenceCloud& b, double epsilon) {
  if (a.frames != b.frames || a.points != b.points)
    throw std::invalid_argument("EMD needs sequences with equal frame and point counts");
  double sum = 0;
  for (int64_t f = 0; f < a.frames; ++f) sum += emd_auction(a.frame(f), b.frame(f), a.points, epsilon);
  return sum / std::max<int64_t>(a.frames, 1);
}

}  // namespace dnf::metrics
