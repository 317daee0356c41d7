// anim-info's work: what is inside a mesh, a mesh sequence or any dnf4d HDF5 file, as JSON
// (format, root attributes, datasets with dtype and shape; for meshes and sequences frames,
// vertices, triangles, frame-0 topology and per-frame bounding boxes) and as text.
#pragma once
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

namespace dnf::geometry {

// "-" reads stdin (HDF5 or .anime by content). InputError (exit 3) for an unreadable file.
nlohmann::json describe_file(const std::string& path);
// The description as the text anim-info prints without --json.
void print_description(const nlohmann::json& j, std::ostream& out);

}  // namespace dnf::geometry
