// From fields to an animated mesh (supplement sec. 1.3): the shape field into a level set and a mesh, then
// every vertex moved by the motion field of each frame; faces stay.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "common/io/mesh.hpp"
#include "common/meshing/sdf_grid.hpp"

namespace dnf::meshing {

// Maps n frame-0 points (xyz interleaved) to their positions in one frame (3n floats).
using PointMap = std::function<void(const float* xyz, int64_t n, float* out)>;

struct Extracted {
  MeshSequence sequence;  // one frame per PointMap (one frame, the mesh itself, when none)
  Mesh mesh;              // the level set's mesh before any motion
  SdfGrid level_set;
  double motion_seconds = 0;
  int64_t dropped_faces = 0;  // faces of small pieces removed (GridOptions::min_component)
};

Extracted extract_sequence(const SdfFunction& shape, const std::vector<PointMap>& frames, const GridOptions& opt);

// `mesh` moved by each frame's map (one frame, the mesh itself, when none): its vertex order
// and faces are kept. Failure naming `where` when a map returns a non-finite position.
MeshSequence animate_mesh(const Mesh& mesh, const std::vector<PointMap>& frames, const std::string& where);

// normalised = (input - translation) * scale  =>  input = normalised / scale + translation.
void denormalize(MeshSequence& s, const std::array<double, 3>& translation, double scale);

}  // namespace dnf::meshing
