// dnf.sdf-samples and dnf.motion-samples (see samples.hpp).
#include "common/formats/samples.hpp"

#include <cmath>

#include "common/formats/check.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

namespace {
constexpr const char* kSdfFormat = "dnf.sdf-samples";
constexpr const char* kMotionFormat = "dnf.motion-samples";
constexpr int kSamplesMajor = 1;
}  // namespace

std::string sequence_name(const h5::Reader& r) {
  const auto a = r.attr_or("", "name", "");
  if (a.is_string() && !a.get<std::string>().empty()) return a.get<std::string>();
  std::string n = r.path();
  if (auto s = n.find_last_of('/'); s != std::string::npos) n = n.substr(s + 1);
  if (auto d = n.find('.'); d != std::string::npos && d > 0) n = n.substr(0, d);
  return n;
}

void write_sdf_samples(h5::Writer& w, const SdfSamplesFile& f) {
  const SdfSamples& s = f.samples;
  w.set_format(kSdfFormat, "1.0");
  w.write("points", s.points.data(), {s.size(), 3});
  w.write("sdf", s.sdf.data(), {s.size()});
  w.write("kind", s.kind.data(), {s.size()});
  w.set_attr("name", f.name);
  write_normalization(w, f.normalization);
  int64_t uniform = 0;
  for (uint8_t k : s.kind) uniform += k == kUniformSample;
  w.set_attr("resolution", f.resolution);
  w.set_attr("near_dist", f.near_dist);
  w.set_attr("uniform_count", uniform);
  w.set_attr("near_count", s.size() - uniform);
}

SdfSamplesFile read_sdf_samples(const h5::Reader& r) {
  r.expect_format(kSdfFormat, kSamplesMajor);
  SdfSamplesFile f;
  auto points = r.read_f32("points", {-1, 3});
  const int64_t n = points.dim(0);
  if (n < 1) throw InputError("no samples", r.path() + ": points");
  auto sdf = r.read_f32("sdf", {n});
  auto kind = r.read_u8("kind", {n});
  check_finite(points.data, r.path() + ": points");
  check_finite(sdf.data, r.path() + ": sdf");
  for (int64_t i = 0; i < n; ++i)
    if (kind.data[i] > kNearSample)
      throw InputError("sample " + std::to_string(i) + " has unknown kind " + std::to_string(kind.data[i]),
                       r.path() + ": kind");
  f.samples.points = std::move(points.data);
  f.samples.sdf = std::move(sdf.data);
  f.samples.kind = std::move(kind.data);
  f.name = sequence_name(r);
  f.normalization = read_normalization(r);
  const auto res = r.attr_or("", "resolution", 0);
  f.resolution = res.is_number_integer() ? res.get<int64_t>() : 0;
  const auto nd = r.attr_or("", "near_dist", 0.02);
  f.near_dist = nd.is_number() ? nd.get<double>() : 0.02;
  return f;
}

SdfSamplesFile read_sdf_samples(const std::string& path) { return read_sdf_samples(h5::Reader(path)); }

void write_motion_samples(h5::Writer& w, const MotionSamplesFile& f) {
  const MotionSamples& s = f.samples;
  const int64_t count = s.surface.size();
  w.set_format(kMotionFormat, "1.0");
  w.write("tri_ids", s.surface.tri_ids.data(), {count});
  w.write("bary", s.surface.bary.data(), {count, 3});
  w.write("offsets", s.surface.offsets.data(), {count});
  w.write("points", s.points.data(), {s.frames, count, 3});
  w.set_attr("name", f.name);
  write_normalization(w, f.normalization);
  w.set_attr("source_frames", f.source_frames);
}

MotionSamplesFile read_motion_samples(const h5::Reader& r) {
  r.expect_format(kMotionFormat, kSamplesMajor);
  MotionSamplesFile f;
  auto tri = r.read_i32("tri_ids", {-1});
  const int64_t n = tri.dim(0);
  if (n < 1) throw InputError("no samples", r.path() + ": tri_ids");
  auto bary = r.read_f32("bary", {n, 3});
  auto off = r.read_f32("offsets", {n});
  auto pts = r.read_f32("points", {-1, n, 3});
  if (pts.dim(0) < 1) throw InputError("no frames", r.path() + ": points");
  for (int64_t i = 0; i < n; ++i)
    if (tri.data[i] < 0) throw InputError("negative triangle id at sample " + std::to_string(i), r.path() + ": tri_ids");
  check_finite(bary.data, r.path() + ": bary");
  check_finite(off.data, r.path() + ": offsets");
  check_finite(pts.data, r.path() + ": points");
  f.samples.surface.tri_ids = std::move(tri.data);
  f.samples.surface.bary = std::move(bary.data);
  f.samples.surface.offsets = std::move(off.data);
  f.samples.frames = pts.dim(0);
  f.samples.points = std::move(pts.data);
  f.name = sequence_name(r);
  f.normalization = read_normalization(r);
  const auto sf = r.attr_or("", "source_frames", nlohmann::json::array());
  if (sf.is_array())
    for (const auto& v : sf)
      if (v.is_number_integer()) f.source_frames.push_back(v.get<int64_t>());
  return f;
}

MotionSamplesFile read_motion_samples(const std::string& path) { return read_motion_samples(h5::Reader(path)); }

}  // namespace dnf::formats
