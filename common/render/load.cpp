// Loading inputs for the renderer (see load.hpp).
#include "common/render/load.hpp"

#include "common/geometry/level_set.hpp"

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"
#include "common/io/vdb.hpp"

namespace dnf::render {

Mesh mesh_level_set(const std::string& path) {
  const io::LevelSet ls = io::read_level_set(path);
  return geometry::mesh_level_set(*ls.grid, 0.0, path);
}

MeshSequence load_renderable(const std::string& path) {
  if (io::lowercase_extension(path) == ".vdb") return MeshSequence::from_meshes({mesh_level_set(path)});
  return io::read_sequence(path);
}

}  // namespace dnf::render
