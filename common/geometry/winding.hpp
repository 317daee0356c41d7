// Robust inside test: the generalised winding number (Jacobson et al. 2013) of a triangle soup,
// evaluated fast with a bounding-volume hierarchy and far-field dipoles (Barill et al. 2018,
// first order). It is 1 inside and 0 outside a closed, outward-oriented mesh, and degrades
// gracefully (towards 0.5 near the defect only) for small holes, self-intersections and
// overlapping parts, which is why sdf-bake takes signs from it: inside = |winding number| > 0.5
// (the absolute value also accepts meshes, or components, oriented inward: w = -1 inside).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::geometry {

class WindingNumber {
 public:
  // `positions`: (V, 3). `beta`: a node is replaced by its dipole when the query is farther than
  // beta * (node radius) from its centre; 2.5 keeps the error below ~0.07 (tests), far below
  // what the 0.5 threshold needs, at about 1 microsecond per query on a 5k-triangle mesh.
  WindingNumber(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces, double beta = 2.5);
  explicit WindingNumber(const Mesh& m, double beta = 2.5)
      : WindingNumber(m.vertices.empty() ? nullptr : m.vertices[0].data(), m.num_vertices(), m.faces, beta) {}

  double operator()(const std::array<double, 3>& p) const;  // fast (approximate far away)
  double exact(const std::array<double, 3>& p) const;       // sum over every triangle
  // |winding number| > 0.5, decided adaptively: a coarse pass (beta 1.5, measured error < 0.14 on
  // the fixtures next to the surface) settles clear cases, and only answers within 0.3 of 0.5 are
  // recomputed at this object's beta. About 2.5x faster near the surface than operator().
  bool inside(const std::array<double, 3>& p) const;

 private:
  struct Node {
    std::array<double, 3> center;       // area-weighted centroid
    std::array<double, 3> area_normal;  // sum of (area * unit normal)
    double radius2 = 0;                 // squared distance from center to the farthest vertex
    int32_t left = -1, right = -1;      // children (-1: leaf)
    int32_t begin = 0, end = 0;         // triangle range of a leaf
  };
  double evaluate(const std::array<double, 3>& p, double beta2) const;
  int32_t build(std::vector<int32_t>& order, int32_t begin, int32_t end, const std::vector<std::array<double, 3>>& centroids);
  std::vector<Node> nodes_;
  std::vector<std::array<double, 9>> tris_;  // triangle vertices, in leaf order
  double beta2_;
};

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom & Strackee), in [-2pi, 2pi].
double solid_angle(const double* a, const double* b, const double* c);

}  // namespace dnf::geometry
