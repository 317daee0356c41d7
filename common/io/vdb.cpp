// OpenVDB level-set files (see vdb.hpp).
#include "common/io/vdb.hpp"

#include <openvdb/io/Stream.h>

#include <sstream>

#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"

namespace dnf::io {

static void init_openvdb() {
  static const bool once = [] {
    openvdb::initialize();
    return true;
  }();
  (void)once;
}

void write_level_set(const std::string& path, openvdb::FloatGrid::Ptr grid, const h5::Provenance& prov, bool force,
                     const nlohmann::json& extra) {
  init_openvdb();
  if (!grid) throw Failure("no grid to write (" + path + ")");
  if (grid->getName().empty()) grid->setName("sdf");
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->insertMeta("format", openvdb::StringMetadata(prov.format.empty() ? kLevelSetFormat : prov.format));
  grid->insertMeta("format_version", openvdb::StringMetadata(prov.version));
  grid->insertMeta("producer", openvdb::StringMetadata(prov.producer));
  grid->insertMeta("command", openvdb::StringMetadata(prov.command));
  grid->insertMeta("config", openvdb::StringMetadata(prov.config.dump()));
  grid->insertMeta("seed", openvdb::Int64Metadata(static_cast<int64_t>(prov.seed)));
  for (const auto& [k, v] : extra.items()) {
    if (v.is_string()) grid->insertMeta(k, openvdb::StringMetadata(v.get<std::string>()));
    else if (v.is_number_integer()) grid->insertMeta(k, openvdb::Int64Metadata(v.get<int64_t>()));
    else if (v.is_number()) grid->insertMeta(k, openvdb::DoubleMetadata(v.get<double>()));
    else grid->insertMeta(k, openvdb::StringMetadata(v.dump()));
  }
  openvdb::GridPtrVec grids{grid};
  std::ostringstream buf(std::ios::binary);
  openvdb::io::Stream(buf).write(grids);
  const std::string s = buf.str();
  write_all(path, std::vector<char>(s.begin(), s.end()), force);
}

LevelSet read_level_set(const std::string& path, const std::string& grid_name) {
  init_openvdb();
  const std::string where = path == "-" ? "<stdin>" : path;
  const std::vector<char> bytes = read_all(path);
  openvdb::GridPtrVecPtr grids;
  try {
    std::istringstream in(std::string(bytes.begin(), bytes.end()), std::ios::binary);
    openvdb::io::Stream stream(in);
    grids = stream.getGrids();
  } catch (const std::exception& e) {
    throw InputError(std::string("not a readable OpenVDB file: ") + e.what(), where);
  }
  LevelSet out;
  for (const auto& g : *grids) {
    auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    if (!fg || (!grid_name.empty() && fg->getName() != grid_name)) continue;
    out.grid = fg;
    break;
  }
  if (!out.grid)
    throw InputError(grid_name.empty() ? "no float grid in file" : "no float grid named '" + grid_name + "'", where);
  if (out.grid->getGridClass() != openvdb::GRID_LEVEL_SET) throw InputError("grid is not a level set", where);
  for (auto it = out.grid->beginMeta(); it != out.grid->endMeta(); ++it) {
    const auto& m = *it->second;
    if (m.typeName() == openvdb::StringMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::StringMetadata&>(m).value();
    else if (m.typeName() == openvdb::Int64Metadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::Int64Metadata&>(m).value();
    else if (m.typeName() == openvdb::DoubleMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::DoubleMetadata&>(m).value();
    else if (m.typeName() == openvdb::FloatMetadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::FloatMetadata&>(m).value();
    else if (m.typeName() == openvdb::Int32Metadata::staticTypeName())
      out.metadata[it->first] = static_cast<const openvdb::Int32Metadata&>(m).value();
  }
  return out;
}

}  // namespace dnf::io
