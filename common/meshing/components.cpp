// Small-component removal (see components.hpp).
#include "common/meshing/components.hpp"

#include <algorithm>

#include "common/geometry/topology.hpp"

namespace dnf::meshing {

int64_t drop_small_components(Mesh& mesh, double min_fraction) {
  if (min_fraction <= 0 || mesh.faces.empty()) return 0;
  int64_t count = 0;
  const std::vector<int32_t> label = geometry::face_components(mesh.faces, mesh.num_vertices(), &count);
  if (count <= 1) return 0;
  std::vector<int64_t> size(count, 0);
  for (int32_t l : label) ++size[l];
  const int64_t largest = *std::max_element(size.begin(), size.end());
  std::vector<Tri> kept;
  kept.reserve(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    if (size[label[f]] >= min_fraction * largest) kept.push_back(mesh.faces[f]);
  const int64_t removed = static_cast<int64_t>(mesh.faces.size() - kept.size());
  std::vector<int32_t> remap(mesh.vertices.size(), -1);
  for (const Tri& t : kept)
    for (int32_t v : t) remap[v] = 0;
  std::vector<Vec3f> vertices;
  for (size_t v = 0; v < mesh.vertices.size(); ++v)
    if (remap[v] == 0) {
      remap[v] = static_cast<int32_t>(vertices.size());
      vertices.push_back(mesh.vertices[v]);
    }
  for (Tri& t : kept)
    for (int32_t& v : t) v = remap[v];
  mesh.vertices = std::move(vertices);
  mesh.faces = std::move(kept);
  return removed;
}

}  // namespace dnf::meshing
