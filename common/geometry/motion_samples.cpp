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

void write_motion_samples(h5::Writer& w, const MotionSamples& s, const std::string& name, const Normalization& n,
                          const std::vector<int64_t>& source_frames) {
  const int64_t count = s.surface.size();
  w.write("tri_ids", s.surface.tri_ids.data(), {count});
  w.write("bary", s.surface.bary.data(), {count, 3});
  w.write("offsets", s.surface.offsets.data(), {count});
  w.write("points", s.points.data(), {s.frames, count, 3});
  w.set_attr("name", name);
  write_normalization(w, n);
  w.set_attr("source_frames", source_frames);
}

MotionSamplesFile read_motion_samples(const h5::Reader& r) {
  r.expect_format(kMotionSamplesFormat, kMotionSamplesMajor);
  MotionSamplesFile f;
  auto tri = r.read_i32("tri_ids", {-1});
  const int64_t n = tri.dim(0);
  auto bary = r.read_f32("bary", {n, 3});
  auto off = r.read_f32("offsets", {n});
  auto pts = r.read_f32("points", {-1, n, 3});
  for (int64_t i = 0; i < n; ++i)
    if (tri.data[i] < 0) throw InputError("negative triangle id at sample " + std::to_string(i), r.path() + ":tri_ids");
  for (float v : bary.data)
    if (!std::isfinite(v)) throw InputError("non-finite barycentric coordinate", r.path() + ":bary");
  for (float v : off.data)
    if (!std::isfinite(v)) throw InputError("non-finite offset", r.path() + ":offsets");
  for (float v : pts.data)
    if (!std::isfinite(v)) throw InputError("non-finite position", r.path() + ":points");
  f.samples.surface.tri_ids = std::move(tri.data);
  f.samples.surface.bary = std::move(bary.data);
  f.samples.surface.offsets = std::move(off.data);
  f.samples.frames = pts.dim(0);
  f.samples.points = std::move(pts.data);
  f.name = r.attr_or("", "name", "").get<std::string>();
  f.normalization = read_normalization(r);
  return f;
}

MotionSamplesFile read_motion_samples(const std::string& path) { return read_motion_samples(h5::Reader(path)); }

}  // namespace dnf::geometry
