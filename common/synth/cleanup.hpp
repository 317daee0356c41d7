// Mesh-sequence repair for imported assets: welding vertices that coincide in every frame
// (UV and normal seams split them in most formats), dropping degenerate and duplicate
// triangles, and making the winding consistent and outward.
#pragma once
#include <cstdint>

#include "common/io/mesh.hpp"

namespace dnf::synth {

struct WeldStats {
  int64_t merged_vertices = 0;
  int64_t dropped_faces = 0;  // degenerate or duplicate after welding
  int64_t unreferenced_removed = 0;
};

// Vertices whose positions are within `tolerance` of each other in EVERY frame become one.
WeldStats weld_sequence(MeshSequence& seq, double tolerance);

// Flips faces so each connected component is consistently oriented (where the surface
// allows) and, for closed components, encloses positive volume in frame 0. Returns the
// number of flipped faces.
int64_t orient_outward(MeshSequence& seq);

}  // namespace dnf::synth
