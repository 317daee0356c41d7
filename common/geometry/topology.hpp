// Topological checks of a triangle mesh: closed, manifold, consistently oriented, components.
#pragma once
#include <cstdint>
#include <vector>

#include "common/io/mesh.hpp"

namespace dnf::geometry {

struct Topology {
  int64_t vertices = 0, faces = 0, edges = 0;
  int64_t boundary_edges = 0;       // edges with one face
  int64_t nonmanifold_edges = 0;    // edges with more than two faces
  int64_t nonmanifold_vertices = 0; // vertices whose faces do not form one fan
  int64_t misoriented_edges = 0;    // two-face edges traversed the same way by both
  int64_t degenerate_faces = 0;     // faces repeating a vertex
  int64_t unreferenced_vertices = 0;
  int64_t components = 0;           // connected components of the faces
  bool closed() const { return boundary_edges == 0 && nonmanifold_edges == 0; }
  bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0 && degenerate_faces == 0; }
  bool oriented() const { return misoriented_edges == 0; }
  int64_t euler() const { return vertices - unreferenced_vertices - edges + faces; }
};

Topology analyze(const std::vector<Tri>& faces, int64_t num_vertices);
inline Topology analyze(const Mesh& m) { return analyze(m.faces, m.num_vertices()); }

// Component label (0..components-1) of every face.
std::vector<int32_t> face_components(const std::vector<Tri>& faces, int64_t num_vertices, int64_t* count = nullptr);

}  // namespace dnf::geometry
