// Signed distance fields evaluated on a grid over [-1, 1]^3 into an OpenVDB level set, and the
// level set meshed at iso 0 (supplement sec. 1.3). The field is any callback, so the same path serves the
// dictionary networks, analytic test shapes and benchmarks.
//
// Sparse evaluation: the field is first evaluated on a coarse lattice (every `coarse_stride`-th
// node); then, octree-style, cells whose corners change sign or where some corner has
// |value| <= safety * (half the cell diagonal + the 3-voxel band) are split in halves and the
// new corners evaluated, level by level down to single voxels. For a distance function, clamped or not (the shape field is trained on
// clamp(sdf, +-0.1)), this finds every fine node within the band: such a node lies in some cell
// whose nearest corner is within half a diagonal, so that corner's |value| is within the bound,
// as long as the bound stays below the clamp. Hence `max_threshold` (0.09) picks the stride.
// Both paths then store the same voxels, so their meshes agree exactly.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include <openvdb/openvdb.h>

#include "common/io/mesh.hpp"

namespace dnf::meshing {

// Fills sdf[0..n) with the field at points xyz[0..3n) (interleaved). Called from one thread
// with batches of up to GridOptions::batch points.
using SdfFunction = std::function<void(const float* xyz, int64_t n, float* sdf)>;

struct GridOptions {
  int resolution = 128;   // nodes per axis over [-1, 1] (voxel size 2 / (resolution - 1))
  bool sparse = true;
  int coarse_stride = 0;  // fine voxels per coarse cell edge; 0 = auto (largest of 8, 4, 2 whose
                          // bound is <= max_threshold, else dense); 1 = dense
  double safety = 1.0;    // factor on the refinement bound (above)
  double max_threshold = 0.09;  // auto stride keeps the bound below this (the field's clamp)
  int64_t batch = 65536;  // points per callback call
  std::string where;      // names the field in errors ("no surface (<where>)")
  double min_component = 0;  // drop mesh pieces with fewer faces than this x the largest (0 = keep all)
};

struct GridStats {
  int64_t coarse_evaluations = 0;
  int64_t fine_evaluations = 0;
  int64_t evaluations = 0;        // coarse + fine (dense: resolution^3)
  int64_t dense_evaluations = 0;  // resolution^3, for comparison
  int64_t refined_cells = 0, coarse_cells = 0;
  int64_t active_voxels = 0;
  int stride = 1;
  double seconds = 0;
};

struct SdfGrid {
  openvdb::FloatGrid::Ptr grid;  // level set: voxel size 2/(res-1), index (0,0,0) at (-1,-1,-1)
  GridStats stats;
  double voxel_size = 0;
};

// Evaluates the field (sparse or dense per options) into a narrow-band level set: a voxel is
// active when |value| < 3 voxels or it has a 6-neighbour of the other sign; inactive values are
// +-background by signed flood fill. Throws dnf::InputError "no surface" when the evaluated
// values never change sign.
SdfGrid evaluate_sdf(const SdfFunction& field, const GridOptions& opt);

// The stride evaluate_sdf uses for these options (1 = dense).
int effective_stride(const GridOptions& opt);
// The largest |value| evaluate_sdf decides anything from for these options: the level set's
// band (3 voxels) and, sparse, the refinement bound of the coarsest cells. Values of larger
// magnitude only give their sign.
double decision_bound(const GridOptions& opt);

}  // namespace dnf::meshing
