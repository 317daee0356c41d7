// The preset keys of sdf-bake and mesh-sample (see sdf_bake.hpp, motion_samples.hpp).
#include "common/geometry/motion_samples.hpp"
#include "common/geometry/sdf_bake.hpp"

namespace dnf::geometry {

cli::KeyTable mesh_sample_keys() {
  return {cli::integer_key("points", 1, 1e9, "Number of samples on frame 0"),
          cli::text_key("offset_dist", {"gaussian", "uniform"}, "Normal offsets of the off-surface samples"),
          cli::real_key("offset_sigma", 0, 1, "Gaussian standard deviation, or half-width of the uniform offsets"),
          cli::real_key("surface_fraction", 0, 1, "Fraction of samples exactly on the surface (offset 0)"),
          cli::frames_key(0, "Frames to keep, from frame 0 (0 = all)")};
}

cli::KeyTable sdf_bake_keys() {
  return {cli::integer_key("resolution", 2, 2048, "Level-set resolution over [-1,1]^3 (voxel size 2/R)"),
          cli::integer_key("uniform", 0, 1e9, "Number of points uniform in [-1,1]^3"),
          cli::integer_key("near", 0, 1e9, "Number of points near the surface"),
          cli::real_key("near_dist", 1e-9, 1, "Near points lie within this distance of the surface"),
          cli::real_key("band", 1e-9, 2, "Half-width of the level set's narrow band (world units, at least the training clamp)")};
}

}  // namespace dnf::geometry
