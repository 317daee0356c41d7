// Narrow-band level sets (see level_set.hpp).
#include "common/geometry/level_set.hpp"

#include <cmath>

#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>

#include "common/io/error.hpp"

namespace dnf::geometry {

openvdb::math::Transform::Ptr unit_box_transform(int resolution) {
  const double h = 2.0 / resolution;
  auto xform = openvdb::math::Transform::createLinearTransform(h);
  xform->postTranslate(openvdb::Vec3d(-1.0 + 0.5 * h));
  return xform;
}

openvdb::FloatGrid::Ptr bake_level_set(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                                       const MeshDistance& distance, const WindingNumber& winding, int resolution,
                                       double band) {
  static const bool once = [] {
    openvdb::initialize();
    return true;
  }();
  (void)once;
  if (resolution < 2) throw UsageError("--resolution must be at least 2 (got " + std::to_string(resolution) + ")");
  if (!(band > 0)) throw UsageError("--band must be positive");
  const auto xform = unit_box_transform(resolution);
  const double h = 2.0 / resolution;
  std::vector<openvdb::Vec3s> points(static_cast<size_t>(num_vertices));
  // The mesh adapter takes index-space points.
  for (int64_t v = 0; v < num_vertices; ++v)
    points[v] = xform->worldToIndex(openvdb::Vec3d(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]));
  std::vector<openvdb::Vec3I> tris(faces.size());
  for (size_t i = 0; i < faces.size(); ++i)
    tris[i] = openvdb::Vec3I(static_cast<uint32_t>(faces[i][0]), static_cast<uint32_t>(faces[i][1]),
                             static_cast<uint32_t>(faces[i][2]));
  const float width_voxels = static_cast<float>(std::ceil(band / h) + 1.0);
  // The closest-triangle index grid OpenVDB computes on the way gives each voxel's query a hint.
  openvdb::Int32Grid index_grid;
  const openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(points, tris);
  auto grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(adapter, *xform, width_voxels, width_voxels,
                                                               openvdb::tools::UNSIGNED_DISTANCE_FIELD, &index_grid);
  // Exact distance and winding-number sign at every active voxel's centre.
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid->tree());
  leaves.foreach([&](openvdb::FloatTree::LeafNodeType& leaf, size_t) {
    auto index = index_grid.getConstAccessor();
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const openvdb::Vec3d w = xform->indexToWorld(it.getCoord());
      const std::array<double, 3> p{w.x(), w.y(), w.z()};
      const double d = distance.distance(p, index.getValue(it.getCoord()));
      it.setValue(static_cast<float>(winding.inside(p) ? -d : d));
    }
  });
  openvdb::tools::signedFloodFill(grid->tree());
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->setName("sdf");
  return grid;
}

Mesh mesh_level_set(const openvdb::FloatGrid& grid, double iso, const std::string& where) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, iso, 0.0, true);
  Mesh m;
  m.vertices.reserve(points.size());
  for (const auto& p : points) m.vertices.push_back({p.x(), p.y(), p.z()});
  m.faces.reserve(triangles.size() + 2 * quads.size());
  const auto len2 = [&](uint32_t a, uint32_t b) { return (points[a] - points[b]).lengthSqr(); };
  // volumeToMesh winds faces clockwise seen from outside for a negative-inside level set, so each
  // face is reversed: (a, c, b).
  const auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    m.faces.push_back({static_cast<int32_t>(a), static_cast<int32_t>(c), static_cast<int32_t>(b)});
  };
  for (const auto& t : triangles) add(t[0], t[1], t[2]);
  for (const auto& q : quads) {
    if (len2(q[0], q[2]) <= len2(q[1], q[3])) {
      add(q[0], q[1], q[2]);
      add(q[0], q[2], q[3]);
    } else {
      add(q[0], q[1], q[3]);
      add(q[1], q[2], q[3]);
    }
  }
  if (m.faces.empty()) throw InputError("no surface: the level set has no zero crossing to mesh", where);
  return m;
}

}  // namespace dnf::geometry
