// The training-sample files: dnf.sdf-samples (sdf-bake: signed distances of frame 0) and
// dnf.motion-samples (mesh-sample: surface correspondences over the frames). One owner for
// their datasets and attributes (docs/formats.md "Training samples"); readers check everything.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/formats/normalization.hpp"
#include "common/io/h5.hpp"

namespace dnf::formats {

enum SampleKind : uint8_t { kUniformSample = 0, kNearSample = 1 };

struct SdfSamples {
  std::vector<float> points;  // (N, 3), uniform ones first
  std::vector<float> sdf;     // (N), negative inside
  std::vector<uint8_t> kind;  // (N), SampleKind
  int64_t size() const { return static_cast<int64_t>(sdf.size()); }
};

struct SdfSamplesFile {
  std::string name;  // the sequence's name (attribute `name`, else the file name up to its first dot)
  Normalization normalization;
  int64_t resolution = 0;    // level-set resolution of the run (informative)
  double near_dist = 0.02;   // near points lie within this distance of the surface
  SdfSamples samples;
};

// Points on frame 0 as (triangle, barycentrics, offset along the unit triangle normal).
struct SurfaceSamples {
  std::vector<int32_t> tri_ids;  // (N)
  std::vector<float> bary;       // (N, 3), each row sums to 1
  std::vector<float> offsets;    // (N)
  int64_t size() const { return static_cast<int64_t>(tri_ids.size()); }
};

struct MotionSamples {
  SurfaceSamples surface;
  int64_t frames = 0;
  std::vector<float> points;  // (F, N, 3): the samples evaluated on frame t's triangles and normals
};

struct MotionSamplesFile {
  std::string name;
  Normalization normalization;
  std::vector<int64_t> source_frames;  // input frame of each stored frame (F)
  MotionSamples samples;
};

// Writes the format attributes, datasets and attributes into `w` (the caller commits).
void write_sdf_samples(h5::Writer& w, const SdfSamplesFile& f);
void write_motion_samples(h5::Writer& w, const MotionSamplesFile& f);
// Check format and version, every dataset's dtype and shape, finite values and sample kinds;
// InputError (exit 3) naming the file and the dataset.
SdfSamplesFile read_sdf_samples(const h5::Reader& r);
SdfSamplesFile read_sdf_samples(const std::string& path);
MotionSamplesFile read_motion_samples(const h5::Reader& r);
MotionSamplesFile read_motion_samples(const std::string& path);

// The `name` attribute of a samples file, else its file name up to the first dot.
std::string sequence_name(const h5::Reader& r);

}  // namespace dnf::formats
