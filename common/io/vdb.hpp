// OpenVDB level sets (FloatGrid, grid class level set) with dnf4d metadata, "-" for stdin/stdout.
#pragma once
#include <string>
#include <vector>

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
// Our files carry a checksum (file metadata "dnf_checksum") checked before OpenVDB parses the
// trees; a file without one (from another program) is parsed first in a child process with
// memory and time limits, so a damaged one is an InputError, never a crash.
LevelSet read_level_set(const std::string& path, const std::string& grid_name = "");
// The same for bytes already read; `where` names them in messages.
LevelSet parse_level_set(const std::vector<char>& bytes, const std::string& where, const std::string& grid_name = "");

}  // namespace dnf::io
