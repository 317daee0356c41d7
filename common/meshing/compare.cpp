// Vertex-set Hausdorff distance with a uniform hash grid (see compare.hpp).
#include "common/meshing/compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace dnf::meshing {

namespace {
class HashGrid {
 public:
  explicit HashGrid(const Mesh& m) : m_(m) {
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = std::numeric_limits<double>::max(), hi[k] = -lo[k];
    for (const auto& v : m.vertices)
      for (int k = 0; k < 3; ++k) lo[k] = std::min<double>(lo[k], v[k]), hi[k] = std::max<double>(hi[k], v[k]);
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9});
    cell_ = extent / std::max(1.0, std::cbrt(static_cast<double>(m.vertices.size())));
    for (size_t i = 0; i < m.vertices.size(); ++i) cells_[key(coord(m.vertices[i]))].push_back(static_cast<int>(i));
    for (int k = 0; k < 3; ++k) lo_[k] = static_cast<int64_t>(std::floor(lo[k] / cell_)), hi_[k] = static_cast<int64_t>(std::floor(hi[k] / cell_));
  }
  double nearest(const Vec3f& p) const {
    const auto c = coord(p);
    double best = std::numeric_limits<double>::infinity();
    const int64_t span = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]}) + 2;
    for (int64_t r = 0;; ++r) {
      for (int64_t dx = -r; dx <= r; ++dx)
        for (int64_t dy = -r; dy <= r; ++dy)
          for (int64_t dz = -r; dz <= r; ++dz) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // the ring only
            const auto it = cells_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
            if (it == cells_.end()) continue;
            for (int i : it->second) {
              double d = 0;
              for (int k = 0; k < 3; ++k) d += (double(p[k]) - m_.vertices[i][k]) * (double(p[k]) - m_.vertices[i][k]);
              best = std::min(best, d);
            }
          }
      // Points outside ring r are at least r * cell away.
      if (best <= (r * cell_) * (r * cell_) || r > span + std::abs(c[0]) + std::abs(c[1]) + std::abs(c[2])) break;
    }
    return std::sqrt(best);
  }

 private:
  std::array<int64_t, 3> coord(const Vec3f& p) const {
    return {static_cast<int64_t>(std::floor(p[0] / cell_)), static_cast<int64_t>(std::floor(p[1] / cell_)),
            static_cast<int64_t>(std::floor(p[2] / cell_))};
  }
  static int64_t key(const std::array<int64_t, 3>& c) {
    return (c[0] * 73856093) ^ (c[1] * 19349663) ^ (c[2] * 83492791);
  }
  const Mesh& m_;
  double cell_ = 1;
  int64_t lo_[3], hi_[3];
  std::unordered_map<int64_t, std::vector<int>> cells_;
};
}  // namespace

double vertex_hausdorff(const Mesh& a, const Mesh& b) {
  if (a.vertices.empty() || b.vertices.empty())
    return a.vertices.empty() && b.vertices.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  const HashGrid ga(a), gb(b);
  double h = 0;
  for (const auto& v : a.vertices) h = std::max(h, gb.nearest(v));
  for (const auto& v : b.vertices) h = std::max(h, ga.nearest(v));
  return h;
}

}  // namespace dnf::meshing
