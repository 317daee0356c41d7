// OpenVDB level sets (FloatGrid, grid class level set) with dnf4d metadata, "-" for stdin/stdout.
#pragma once
#include <string>

#include <nlohmann/json.hpp>
#include <openvdb/openvdb.h>

#include "common/io/h5.hpp"

namespace dnf::io {

inline constexpr const char* kLevelSetFormat = "dnf.level-set";

// Stores the grid (named by grid->getName(), "sdf" when empty) with the provenance as grid
// metadata (format, format_version, producer, command, config, seed) plus `extra` entries.
void write_level_set(const std::string& path, openvdb::FloatGrid::Ptr grid, const h5::Provenance& prov,
                     bool force, const nlohmann::json& extra = nlohmann::json::object());

struct LevelSet {
  openvdb::FloatGrid::Ptr grid;
  nlohmann::json metadata = nlohmann::json::object();  // every string/number metadata entry
};
// Reads the first FloatGrid (or the one named `grid_name`); checks it is a level set.
LevelSet read_level_set(const std::string& path, const std::string& grid_name = "");

}  // namespace dnf::io
