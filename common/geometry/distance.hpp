// Exact point-to-mesh distance: CGAL's AABB tree over the triangles (double precision).
// Built once, then queried from many threads (queries are read-only).
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::geometry {

struct ClosestPoint {
  double distance = 0;                   // unsigned Euclidean distance
  std::array<double, 3> point{0, 0, 0};  // closest point on the mesh
  int32_t triangle = -1;
};

class MeshDistance {
 public:
  // `positions`: (V, 3). Degenerate (zero-area) triangles are left out of the tree.
  MeshDistance(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces);
  explicit MeshDistance(const Mesh& m)
      : MeshDistance(m.vertices.empty() ? nullptr : m.vertices[0].data(), m.num_vertices(), m.faces) {}
  ~MeshDistance();
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  ClosestPoint closest(const std::array<double, 3>& p) const;
  // Same result, faster when `hint_triangle` (an input triangle id) is near the closest one: its
  // first vertex bounds the search instead of CGAL's kd-tree guess. -1 = no hint.
  ClosestPoint closest(const std::array<double, 3>& p, int32_t hint_triangle) const;
  double distance(const std::array<double, 3>& p, int32_t hint_triangle) const {
    return closest(p, hint_triangle).distance;
  }
  double distance(const std::array<double, 3>& p) const { return closest(p).distance; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dnf::geometry
