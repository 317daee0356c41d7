// Fast generalised winding numbers over a BVH (see winding.hpp).
#include "common/geometry/winding.hpp"

#include <algorithm>
#include <cmath>

namespace dnf::geometry {
namespace {

constexpr int kLeafSize = 8;
constexpr double kInv4Pi = 0.07957747154594767;

}  // namespace

double solid_angle(const double* a, const double* b, const double* c) {
  const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const double bxc0 = b[1] * c[2] - b[2] * c[1], bxc1 = b[2] * c[0] - b[0] * c[2], bxc2 = b[0] * c[1] - b[1] * c[0];
  const double num = a[0] * bxc0 + a[1] * bxc1 + a[2] * bxc2;
  const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double ac = a[0] * c[0] + a[1] * c[1] + a[2] * c[2];
  const double bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
  const double den = la * lb * lc + ab * lc + ac * lb + bc * la;
  return 2.0 * std::atan2(num, den);
}

WindingNumber::WindingNumber(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces, double beta)
    : beta2_(beta * beta) {
  // Zero-area triangles add nothing to the winding number (and could only add atan2 noise).
  std::vector<std::array<double, 9>> tris;
  std::vector<std::array<double, 3>> centroids;
  tris.reserve(faces.size());
  centroids.reserve(faces.size());
  for (const Tri& f : faces) {
    std::array<double, 9> t;
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) t[3 * k + d] = positions[3 * f[k] + d];
    const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]}, v[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
    if (u[1] * v[2] - u[2] * v[1] == 0 && u[2] * v[0] - u[0] * v[2] == 0 && u[0] * v[1] - u[1] * v[0] == 0) continue;
    tris.push_back(t);
    centroids.push_back({(t[0] + t[3] + t[6]) / 3.0, (t[1] + t[4] + t[7]) / 3.0, (t[2] + t[5] + t[8]) / 3.0});
  }
  const int32_t n = static_cast<int32_t>(tris.size());
  std::vector<int32_t> order(tris.size());
  for (int32_t i = 0; i < n; ++i) order[i] = i;
  nodes_.reserve(2 * tris.size() / kLeafSize + 2);
  tris_ = std::move(tris);  // build() reads tris_ through `order`
  if (n > 0) build(order, 0, n, centroids);
  std::vector<std::array<double, 9>> sorted(tris_.size());
  for (int32_t i = 0; i < n; ++i) sorted[i] = tris_[order[i]];
  tris_ = std::move(sorted);
}

int32_t WindingNumber::build(std::vector<int32_t>& order, int32_t begin, int32_t end,
                             const std::vector<std::array<double, 3>>& centroids) {
  const int32_t id = static_cast<int32_t>(nodes_.size());
  nodes_.emplace_back();
  Node node;
  node.begin = begin;
  node.end = end;
  // Dipole of the cluster: area-weighted centre and summed area vector.
  double area = 0;
  std::array<double, 3> weighted{0, 0, 0}, mean{0, 0, 0}, an{0, 0, 0};
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (int32_t i = begin; i < end; ++i) {
    const auto& t = tris_[order[i]];
    const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
    const double v[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
    const double c[3] = {0.5 * (u[1] * v[2] - u[2] * v[1]), 0.5 * (u[2] * v[0] - u[0] * v[2]),
                         0.5 * (u[0] * v[1] - u[1] * v[0])};
    const double a = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    area += a;
    for (int d = 0; d < 3; ++d) {
      an[d] += c[d];
      weighted[d] += a * centroids[order[i]][d];
      mean[d] += centroids[order[i]][d];
      lo[d] = std::min(lo[d], centroids[order[i]][d]);
      hi[d] = std::max(hi[d], centroids[order[i]][d]);
    }
  }
  for (int d = 0; d < 3; ++d) node.center[d] = area > 0 ? weighted[d] / area : mean[d] / (end - begin);
  node.area_normal = an;
  for (int32_t i = begin; i < end; ++i) {
    const auto& t = tris_[order[i]];
    for (int k = 0; k < 3; ++k) {
      const double dx = t[3 * k] - node.center[0], dy = t[3 * k + 1] - node.center[1], dz = t[3 * k + 2] - node.center[2];
      node.radius2 = std::max(node.radius2, dx * dx + dy * dy + dz * dz);
    }
  }
  if (end - begin > kLeafSize) {
    int axis = 0;
    for (int d = 1; d < 3; ++d)
      if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    const int32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int32_t a, int32_t b) { return centroids[a][axis] < centroids[b][axis]; });
    node.left = build(order, begin, mid, centroids);
    node.right = build(order, mid, end, centroids);
  }
  nodes_[id] = node;
  return id;
}

double WindingNumber::operator()(const std::array<double, 3>& p) const { return evaluate(p, beta2_); }

bool WindingNumber::inside(const std::array<double, 3>& p) const {
  constexpr double kCoarseBeta2 = 1.5 * 1.5;
  if (beta2_ > kCoarseBeta2) {
    const double coarse = std::abs(evaluate(p, kCoarseBeta2));
    if (std::abs(coarse - 0.5) > 0.3) return coarse > 0.5;
  }
  return std::abs(evaluate(p, beta2_)) > 0.5;
}

double WindingNumber::evaluate(const std::array<double, 3>& p, double beta2) const {
  if (nodes_.empty()) return 0.0;
  double omega = 0;
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const double r[3] = {node.center[0] - p[0], node.center[1] - p[1], node.center[2] - p[2]};
    const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    if (d2 > beta2 * node.radius2) {
      // Far field: the cluster acts as a dipole, solid angle ~ (c - p) . N / |c - p|^3.
      omega += (r[0] * node.area_normal[0] + r[1] * node.area_normal[1] + r[2] * node.area_normal[2]) /
               (d2 * std::sqrt(d2));
    } else if (node.left < 0) {
      for (int32_t i = node.begin; i < node.end; ++i) {
        const auto& t = tris_[i];
        const double a[3] = {t[0] - p[0], t[1] - p[1], t[2] - p[2]};
        const double b[3] = {t[3] - p[0], t[4] - p[1], t[5] - p[2]};
        const double c[3] = {t[6] - p[0], t[7] - p[1], t[8] - p[2]};
        omega += solid_angle(a, b, c);
      }
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return omega * kInv4Pi;
}

double WindingNumber::exact(const std::array<double, 3>& p) const {
  double omega = 0;
  for (const auto& t : tris_) {
    const double a[3] = {t[0] - p[0], t[1] - p[1], t[2] - p[2]};
    const double b[3] = {t[3] - p[0], t[4] - p[1], t[5] - p[2]};
    const double c[3] = {t[6] - p[0], t[7] - p[1], t[8] - p[2]};
    omega += solid_angle(a, b, c);
  }
  return omega * kInv4Pi;
}

}  // namespace dnf::geometry
