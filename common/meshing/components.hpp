// Dropping the small disconnected pieces ("floaters") that a generated field can leave around
// the animal; the reference keeps them, so this is opt-in (extract --min-component).
#pragma once
#include "common/io/mesh.hpp"

namespace dnf::meshing {

// Removes every connected component with fewer faces than min_fraction x the largest one's,
// then the vertices no face uses (the rest keep their order). Returns the faces removed.
int64_t drop_small_components(Mesh& mesh, double min_fraction);

}  // namespace dnf::meshing
