// Correspondence ("flow") training samples of a sequence (dnf.motion-samples, SPEC.md section 1):
// points on frame 0 as (triangle, barycentrics, normal offset) and where they are in every frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry/normalize.hpp"
#include "common/geometry/sampling.hpp"
#include "common/io/h5.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

inline constexpr const char* kMotionSamplesFormat = "dnf.motion-samples";
inline constexpr int kMotionSamplesMajor = 1;

struct MotionSamples {
  SurfaceSamples surface;     // drawn on frame 0
  int64_t frames = 0;
  std::vector<float> points;  // (F, N, 3): the samples evaluated with frame t's triangles and normals
};

// `seq` is already normalised and frame-selected.
MotionSamples sample_motion(const MeshSequence& seq, const SurfaceSampling& opts, uint64_t seed, const std::string& where);

// Datasets tri_ids, bary, offsets, points; attributes name, normalisation, source_frames.
void write_motion_samples(h5::Writer& w, const MotionSamples& s, const std::string& name, const Normalization& n,
                          const std::vector<int64_t>& source_frames);

struct MotionSamplesFile {
  std::string name;
  Normalization normalization;
  MotionSamples samples;
};
// Checks format, shapes (tri_ids [N], bary [N,3], offsets [N], points [F,N,3]) and finite values.
MotionSamplesFile read_motion_samples(const h5::Reader& r);
MotionSamplesFile read_motion_samples(const std::string& path);

}  // namespace dnf::geometry
