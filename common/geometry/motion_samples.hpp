// Correspondence ("flow") training samples of a sequence (written as dnf.motion-samples by
// common/formats): points on frame 0 as (triangle, barycentrics, normal offset) and where they
// are in every frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/cli/settings.hpp"
#include "common/formats/samples.hpp"
#include "common/geometry/sampling.hpp"
#include "common/io/mesh.hpp"

namespace dnf::geometry {

using formats::MotionSamples;

// The keys of the `mesh_sample` preset section (and the top-level frames).
cli::KeyTable mesh_sample_keys();

// `seq` is already normalised and frame-selected.
MotionSamples sample_motion(const MeshSequence& seq, const SurfaceSampling& opts, uint64_t seed, const std::string& where);

}  // namespace dnf::geometry
