// Welding and orientation (see cleanup.hpp).
#include "common/synth/cleanup.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <unordered_map>

#include "common/geometry/topology.hpp"

namespace dnf::synth {
namespace {

int find_root(std::vector<int32_t>& parent, int32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

WeldStats weld_sequence(MeshSequence& seq, double tol) {
  WeldStats st;
  const int64_t V = seq.num_vertices, F = seq.num_frames;
  std::vector<int32_t> parent(V);
  std::iota(parent.begin(), parent.end(), 0);
  // Spatial hash of frame 0 with cells of size max(tol, tiny); candidates in the 27 cells.
  const double cell = std::max(tol, 1e-12) * 2;
  auto key = [&](int64_t v) {
    const float* p = seq.frame(0) + 3 * v;
    return std::array<int64_t, 3>{static_cast<int64_t>(std::floor(p[0] / cell)),
                                  static_cast<int64_t>(std::floor(p[1] / cell)),
                                  static_cast<int64_t>(std::floor(p[2] / cell))};
  };
  std::map<std::array<int64_t, 3>, std::vector<int32_t>> grid;
  for (int64_t v = 0; v < V; ++v) grid[key(v)].push_back(static_cast<int32_t>(v));
  const double tol2 = tol * tol;
  auto coincide = [&](int64_t a, int64_t b) {
    for (int64_t f = 0; f < F; ++f) {
      const float *p = seq.frame(f) + 3 * a, *q = seq.frame(f) + 3 * b;
      const double d = (double(p[0]) - q[0]) * (double(p[0]) - q[0]) + (double(p[1]) - q[1]) * (double(p[1]) - q[1]) +
                       (double(p[2]) - q[2]) * (double(p[2]) - q[2]);
      if (d > tol2) return false;
    }
    return true;
  };
  for (int64_t v = 0; v < V; ++v) {
    const auto k = key(v);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int32_t u : it->second) {
            if (u >= v) continue;
            const int ru = find_root(parent, u), rv = find_root(parent, static_cast<int32_t>(v));
            if (ru != rv && coincide(u, v)) parent[std::max(ru, rv)] = std::min(ru, rv);
          }
        }
  }
  // New indices in order of first appearance of each class representative (the smallest index).
  std::vector<int32_t> rep(V), newid(V, -1);
  int32_t n = 0;
  for (int64_t v = 0; v < V; ++v) {
    rep[v] = find_root(parent, static_cast<int32_t>(v));
    if (rep[v] == v) newid[v] = n++;
  }
  st.merged_vertices = V - n;
  std::vector<Tri> faces;
  std::set<std::array<int32_t, 3>> seen;
  for (const Tri& t : seq.faces) {
    Tri u{newid[rep[t[0]]], newid[rep[t[1]]], newid[rep[t[2]]]};
    if (u[0] == u[1] || u[1] == u[2] || u[0] == u[2]) {
      ++st.dropped_faces;
      continue;
    }
    std::array<int32_t, 3> s = u;
    std::sort(s.begin(), s.end());
    if (!seen.insert(s).second) {
      ++st.dropped_faces;
      continue;
    }
    faces.push_back(u);
  }
  // Drop vertices no face uses any more.
  std::vector<int32_t> used(n, -1);
  int32_t m = 0;
  for (Tri& t : faces)
    for (int32_t& v : t) {
      if (used[v] < 0) used[v] = m++;
      v = used[v];
    }
  st.unreferenced_removed = n - m;
  std::vector<int32_t> src(m);
  for (int64_t v = 0; v < V; ++v)
    if (rep[v] == v && used[newid[v]] >= 0) src[used[newid[v]]] = static_cast<int32_t>(v);
  std::vector<float> pos(static_cast<size_t>(F * m * 3));
  for (int64_t f = 0; f < F; ++f)
    for (int32_t i = 0; i < m; ++i)
      for (int k = 0; k < 3; ++k) pos[(f * m + i) * 3 + k] = seq.frame(f)[3 * src[i] + k];
  seq.positions = std::move(pos);
  seq.num_vertices = m;
  seq.faces = std::move(faces);
  return st;
}

int64_t orient_outward(MeshSequence& seq) {
  const int64_t T = seq.num_faces();
  // Edge -> faces using it, with the direction they traverse it.
  std::unordered_map<uint64_t, std::vector<std::pair<int32_t, bool>>> edges;
  auto ekey = [](int32_t a, int32_t b) { return (uint64_t(uint32_t(std::min(a, b))) << 32) | uint32_t(std::max(a, b)); };
  for (int32_t f = 0; f < T; ++f)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = seq.faces[f][k], b = seq.faces[f][(k + 1) % 3];
      edges[ekey(a, b)].push_back({f, a < b});
    }
  std::vector<int8_t> state(T, 0);  // 0 unvisited, 1 keep, -1 flip
  int64_t flipped = 0;
  const float* x = seq.frame(0);
  for (int32_t seed = 0; seed < T; ++seed) {
    if (state[seed]) continue;
    std::vector<int32_t> comp;
    std::queue<int32_t> q;
    state[seed] = 1;
    q.push(seed);
    while (!q.empty()) {
      const int32_t f = q.front();
      q.pop();
      comp.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int32_t a = seq.faces[f][k], b = seq.faces[f][(k + 1) % 3];
        const auto& list = edges[ekey(a, b)];
        if (list.size() != 2) continue;  // boundary or non-manifold: do not propagate across
        const bool fwd = (a < b) == (state[f] > 0);  // direction f traverses the edge, as oriented now
        for (const auto& [g, g_dir] : list) {
          if (g == f || state[g]) continue;
          // Neighbour must traverse the edge the opposite way.
          state[g] = (g_dir == fwd) ? -1 : 1;
          q.push(g);
        }
      }
    }
    // Outward: positive signed volume (for a closed component; harmless otherwise).
    double vol = 0;
    for (int32_t f : comp) {
      Tri t = seq.faces[f];
      if (state[f] < 0) std::swap(t[1], t[2]);
      const float *a = x + 3 * t[0], *b = x + 3 * t[1], *c = x + 3 * t[2];
      vol += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
             double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
    }
    const bool invert = vol < 0;
    for (int32_t f : comp) {
      const bool flip = (state[f] < 0) != invert;
      if (flip) std::swap(seq.faces[f][1], seq.faces[f][2]), ++flipped;
    }
  }
  return flipped;
}

}  // namespace dnf::synth
