// What the renderer can draw: mesh sequences (.anime, .h5), single meshes (.obj/.ply/.off)
// and OpenVDB level sets (.vdb, meshed at their zero crossing).
#pragma once
#include <string>

#include "common/io/mesh.hpp"

namespace dnf::render {

MeshSequence load_renderable(const std::string& path);
// The zero level set of a .vdb file as a triangle mesh (world coordinates).
Mesh mesh_level_set(const std::string& path);

}  // namespace dnf::render
