// Edge and vertex-link analysis for topology reports (see topology.hpp).
#include "common/geometry/topology.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace dnf::geometry {
namespace {

struct UnionFind {
  std::vector<int64_t> parent;
  explicit UnionFind(int64_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int64_t find(int64_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int64_t a, int64_t b) { parent[find(a)] = find(b); }
};

uint64_t edge_key(int32_t a, int32_t b) {
  const uint32_t lo = std::min(a, b), hi = std::max(a, b);
  return (static_cast<uint64_t>(lo) << 32) | hi;
}

}  // namespace

std::vector<int32_t> face_components(const std::vector<Tri>& faces, int64_t num_vertices, int64_t* count) {
  UnionFind uf(num_vertices);
  for (const auto& f : faces) {
    uf.unite(f[0], f[1]);
    uf.unite(f[1], f[2]);
  }
  std::unordered_map<int64_t, int32_t> label;
  std::vector<int32_t> out(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) {
    const int64_t root = uf.find(faces[i][0]);
    auto it = label.emplace(root, static_cast<int32_t>(label.size())).first;
    out[i] = it->second;
  }
  if (count) *count = static_cast<int64_t>(label.size());
  return out;
}

Topology analyze(const std::vector<Tri>& faces, int64_t num_vertices) {
  Topology t;
  t.vertices = num_vertices;
  t.faces = static_cast<int64_t>(faces.size());
  // Per undirected edge: number of faces and net direction (+1 for a<b traversal, -1 otherwise).
  struct EdgeUse {
    int32_t count = 0, direction = 0;
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(faces.size() * 2);
  std::vector<uint8_t> used(num_vertices, 0);
  for (const auto& f : faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      ++t.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int32_t a = f[k], b = f[(k + 1) % 3];
      used[a] = 1;
      auto& e = edges[edge_key(a, b)];
      ++e.count;
      e.direction += a < b ? 1 : -1;
    }
  }
  t.edges = static_cast<int64_t>(edges.size());
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++t.boundary_edges;
    else if (e.count > 2) ++t.nonmanifold_edges;
    else if (e.direction != 0) ++t.misoriented_edges;
  }
  t.unreferenced_vertices = std::count(used.begin(), used.end(), 0);
  // A vertex is manifold when the link edges of its faces form one connected fan.
  std::vector<std::vector<std::pair<int32_t, int32_t>>> link(num_vertices);
  for (const auto& f : faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    for (int k = 0; k < 3; ++k) link[f[k]].push_back({f[(k + 1) % 3], f[(k + 2) % 3]});
  }
  std::unordered_map<int32_t, int32_t> local;
  for (int64_t v = 0; v < num_vertices; ++v) {
    if (link[v].empty()) continue;
    local.clear();
    for (const auto& [a, b] : link[v]) {
      local.emplace(a, static_cast<int32_t>(local.size()));
      local.emplace(b, static_cast<int32_t>(local.size()));
    }
    UnionFind uf(static_cast<int64_t>(local.size()));
    for (const auto& [a, b] : link[v]) uf.unite(local[a], local[b]);
    int64_t roots = 0;
    for (int64_t i = 0; i < static_cast<int64_t>(local.size()); ++i) roots += uf.find(i) == i;
    if (roots != 1) ++t.nonmanifold_vertices;
  }
  face_components(faces, num_vertices, &t.components);
  return t;
}

}  // namespace dnf::geometry
