// OpenVDB narrow-band level set of a triangle mesh over [-1, 1]^3, signed by winding numbers.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "common/geometry/distance.hpp"
#include "common/geometry/winding.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

// Voxel size 2 / resolution; voxel (i, j, k) has its centre at -1 + (i + 0.5) * 2 / resolution
// (and likewise j, k), so indices 0 .. resolution-1 tile [-1, 1]^3. The narrow band holds every
// voxel within `band` (world units, plus one voxel) of the surface. OpenVDB's mesh-to-volume finds
// the band's voxels; every active voxel then gets the exact distance from `distance` at its centre
// (OpenVDB's own values are only exact next to the surface) and its sign from `winding` (inside =
// |winding number| > 0.5), so meshes with holes or self-intersections still get right signs;
// inactive values are signed by flood fill.
openvdb::FloatGrid::Ptr bake_level_set(const float* positions, int64_t num_vertices, const std::vector<Tri>& faces,
                                       const MeshDistance& distance, const WindingNumber& winding, int resolution,
                                       double band);

openvdb::math::Transform::Ptr unit_box_transform(int resolution);

// The one level-set-to-mesh conversion of dnf4d (extract, render, synth-animals):
// openvdb::tools::volumeToMesh at `iso`, quads split along their shorter diagonal, faces wound
// counter-clockwise seen from outside (normals point to positive values, outward for a
// negative-inside level set). Throws InputError "no surface" naming `where` when it is empty.
Mesh mesh_level_set(const openvdb::FloatGrid& grid, double iso = 0.0, const std::string& where = "");

}  // namespace dnf::geometry
