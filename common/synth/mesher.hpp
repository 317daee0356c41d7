// Meshes a body plan's signed distance field with OpenVDB (volumeToMesh on a narrow-band
// level set), keeps the largest component and puts vertices and faces in a canonical order,
// so the result is the same whatever the thread count.
#pragma once
#include <cstdint>

#include "common/io/mesh.hpp"
#include "common/synth/body_plan.hpp"

namespace dnf::synth {

struct MeshingStats {
  double voxel_size = 0;
  int attempts = 0;
  int64_t dropped_components = 0;
};

// Closed, 2-manifold, one component, outward winding; about `target_vertices` vertices.
// Throws Failure if no voxel size gives such a mesh.
Mesh mesh_body(const BodyPlan& plan, int64_t target_vertices, MeshingStats* stats = nullptr);

// Meshes the level set of `plan` at one voxel size (no checks, for tests and calibration).
Mesh mesh_at_voxel_size(const BodyPlan& plan, double voxel_size);

// Sorts vertices lexicographically and faces by their (rotated) index triples; keeps winding.
void canonicalize(Mesh& m);
// Keeps the component with the most faces; returns how many were dropped.
int64_t keep_largest_component(Mesh& m);
// Signed volume (positive for outward winding of a closed mesh).
double signed_volume(const Mesh& m);

}  // namespace dnf::synth
