// Correspondence samples (see motion_samples.hpp).
#include "common/geometry/motion_samples.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf::geometry {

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
