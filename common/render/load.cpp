// Loading inputs for the renderer (see load.hpp).
#include "common/render/load.hpp"

#include <openvdb/tools/VolumeToMesh.h>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/vdb.hpp"

namespace dnf::render {

Mesh mesh_level_set(const std::string& path) {
  const io::LevelSet ls = io::read_level_set(path);
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*ls.grid, points, tris, quads, 0.0, 0.0);
  Mesh m;
  for (const auto& p : points) m.vertices.push_back({p.x(), p.y(), p.z()});
  for (const auto& q : quads) {
    m.faces.push_back({int32_t(q[0]), int32_t(q[1]), int32_t(q[2])});
    m.faces.push_back({int32_t(q[0]), int32_t(q[2]), int32_t(q[3])});
  }
  for (const auto& t : tris) m.faces.push_back({int32_t(t[0]), int32_t(t[1]), int32_t(t[2])});
  if (m.faces.empty()) throw InputError("level set has no zero crossing to draw", path);
  return m;
}

MeshSequence load_renderable(const std::string& path) {
  if (io::lowercase_extension(path) == ".vdb") return MeshSequence::from_meshes({mesh_level_set(path)});
  return io::read_sequence(path);
}

}  // namespace dnf::render
