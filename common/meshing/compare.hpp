// Comparing two extracted meshes (sparse vs dense): symmetric Hausdorff distance between their
// vertex sets, for when the topologies differ and vertices cannot be compared one to one.
#pragma once
#include "common/io/mesh.hpp"

namespace dnf::meshing {

// max over both vertex sets of the distance to the nearest vertex of the other (hash grid).
// Empty sets: 0 when both are empty, infinity otherwise.
double vertex_hausdorff(const Mesh& a, const Mesh& b);

}  // namespace dnf::meshing
