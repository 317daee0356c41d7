// Correspondence samples (see motion_samples.hpp).
#include "common/geometry/motion_samples.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf::geometry {

cli::KeyTable mesh_sample_keys() {
  return {cli::integer_key("points", 1, 1e9, "Number of samples on frame 0"),
          cli::text_key("offset_dist", {"gaussian", "uniform"}, "Normal offsets of the off-surface samples"),
          cli::real_key("offset_sigma", 0, 1, "Gaussian standard deviation, or half-width of the uniform offsets"),
          cli::real_key("surface_fraction", 0, 1, "Fraction of samples exactly on the surface (offset 0)"),
          cli::frames_key(0, "Frames to keep, from frame 0 (0 = all)")};
}

MotionSamples sample_motion(const MeshSequence& seq, const SurfaceSampling& opts, uint64_t seed, const std::string& where) {
  MotionSamples m;
  m.surface = sample_surface(seq.frame(0), seq.num_vertices, seq.faces, opts, seed, where);
  m.frames = seq.num_frames;
  const int64_t n = m.surface.size();
  m.points.resize(static_cast<size_t>(m.frames * n * 3));
  for (int64_t f = 0; f < m.frames; ++f) evaluate_samples(seq.frame(f), seq.faces, m.surface, m.points.data() + f * n * 3);
  return m;
}

}  // namespace dnf::geometry
