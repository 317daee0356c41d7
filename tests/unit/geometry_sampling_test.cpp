// Surface sampling (triangle, barycentrics, normal offset) and its evaluation on moving frames.
#include <gtest/gtest.h>

#include <cmath>

#include <tbb/global_control.h>

#include "common/formats/samples.hpp"
#include "common/geometry/motion_samples.hpp"
#include "common/geometry/sampling.hpp"
#include "tests/unit/test_util.hpp"

namespace geo = dnf::geometry;

namespace {

geo::SurfaceSamples sample(const dnf::Mesh& m, int64_t n, double fraction, geo::OffsetDistribution d, double sigma,
                           uint64_t seed = 1) {
  geo::SurfaceSampling s;
  s.count = n;
  s.surface_fraction = fraction;
  s.distribution = d;
  s.sigma = sigma;
  return geo::sample_surface(m.vertices[0].data(), m.num_vertices(), m.faces, s, seed, "test");
}

// Rotation about axis (unit) by angle, as a row-major 3x3 matrix.
std::array<double, 9> rotation(std::array<double, 3> a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {t * a[0] * a[0] + c,        t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1],
          t * a[0] * a[1] + s * a[2], t * a[1] * a[1] + c,        t * a[1] * a[2] - s * a[0],
          t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], t * a[2] * a[2] + c};
}

}  // namespace

TEST(GeometrySampling, BarycentricsAreValidAndOffsetsFollowTheSplit) {
  const auto m = dnf::test::make_torus(0.6f, 0.2f, 32, 16);
  const auto s = sample(m, 10000, 0.5, geo::OffsetDistribution::Gaussian, 0.002);
  ASSERT_EQ(s.size(), 10000);
  double sum2 = 0;
  for (int64_t i = 0; i < s.size(); ++i) {
    ASSERT_GE(s.tri_ids[i], 0);
    ASSERT_LT(s.tri_ids[i], m.num_faces());
    for (int k = 0; k < 3; ++k) EXPECT_GE(s.bary[3 * i + k], 0.f);
    EXPECT_NEAR(s.bary[3 * i] + s.bary[3 * i + 1] + s.bary[3 * i + 2], 1.f, 1e-6);
    if (i < 5000) EXPECT_EQ(s.offsets[i], 0.f);
    else sum2 += double(s.offsets[i]) * s.offsets[i];
  }
  EXPECT_NEAR(std::sqrt(sum2 / 5000), 0.002, 0.0001);
  const auto u = sample(m, 4000, 0.25, geo::OffsetDistribution::Uniform, 0.025);
  double lo = 1, hi = -1;
  for (int64_t i = 1000; i < 4000; ++i) {
    lo = std::min(lo, double(u.offsets[i]));
    hi = std::max(hi, double(u.offsets[i]));
  }
  EXPECT_GE(lo, -0.025);
  EXPECT_LE(hi, 0.025);
  EXPECT_LT(lo, -0.024);
  EXPECT_GT(hi, 0.024);
  EXPECT_EQ(u.offsets[999], 0.f);
}

TEST(GeometrySampling, TrianglesArePickedInProportionToArea) {
  // Two triangles of areas 1.5 and 0.5 (plus a degenerate one that must never be picked).
  dnf::Mesh m;
  m.vertices = {{0, 0, 0}, {3, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {2, 2, 2}};
  m.faces = {{0, 1, 2}, {6, 6, 6}, {3, 4, 5}};
  const auto s = sample(m, 40000, 1.0, geo::OffsetDistribution::Gaussian, 0.0);
  int64_t first = 0;
  for (int32_t t : s.tri_ids) {
    ASSERT_NE(t, 1);
    first += t == 0;
  }
  EXPECT_NEAR(first / 40000.0, 0.75, 0.01);
  // Inside a triangle the points are uniform: the mean is the centroid.
  double mx = 0, my = 0;
  int64_t n = 0;
  std::vector<float> pts(s.size() * 3);
  geo::evaluate_samples(m.vertices[0].data(), m.faces, s, pts.data());
  for (int64_t i = 0; i < s.size(); ++i)
    if (s.tri_ids[i] == 0) {
      mx += pts[3 * i];
      my += pts[3 * i + 1];
      ++n;
    }
  EXPECT_NEAR(mx / n, 1.0, 0.02);
  EXPECT_NEAR(my / n, 1.0 / 3.0, 0.01);
}

TEST(GeometrySampling, PointsAreOnTheSurfacePlusTheirOffset) {
  const float r = 0.8f;
  const auto m = dnf::test::make_sphere(r, 4);
  const auto s = sample(m, 5000, 0.5, geo::OffsetDistribution::Uniform, 0.02);
  std::vector<float> pts(s.size() * 3);
  geo::evaluate_samples(m.vertices[0].data(), m.faces, s, pts.data());
  const auto normals = geo::face_normals(m.vertices[0].data(), m.faces);
  for (int64_t i = 0; i < s.size(); ++i) {
    const double radius = std::sqrt(pts[3 * i] * pts[3 * i] + pts[3 * i + 1] * pts[3 * i + 1] + pts[3 * i + 2] * pts[3 * i + 2]);
    // Faceted sphere: chord sag is ~r * 6e-4; the offset moves outward along the normal.
    EXPECT_NEAR(radius, r + s.offsets[i], 2e-3);
    const auto& n = normals[s.tri_ids[i]];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-12);
  }
}

TEST(GeometrySampling, SameSamplesForAnyThreadCount) {
  const auto m = dnf::test::make_sphere(0.5f, 3);
  geo::SurfaceSamples a, b;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    a = sample(m, 20000, 0.5, geo::OffsetDistribution::Gaussian, 0.002, 9);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 3);
    b = sample(m, 20000, 0.5, geo::OffsetDistribution::Gaussian, 0.002, 9);
  }
  EXPECT_EQ(a.tri_ids, b.tri_ids);
  EXPECT_EQ(a.bary, b.bary);
  EXPECT_EQ(a.offsets, b.offsets);
}

// A rigidly moving mesh: frame t = R_t * frame0 + c_t. The per-frame positions must be the
// transformed frame-0 points, offsets included (normals rotate with the mesh).
TEST(GeometryMotionSamples, RigidMotionGivesTransformedPoints) {
  const auto base = dnf::test::make_torus(0.5f, 0.2f, 48, 24);
  dnf::MeshSequence seq = dnf::MeshSequence::from_meshes({base});
  const int frames = 6;
  std::vector<std::array<double, 9>> rots;
  std::vector<std::array<double, 3>> shifts;
  seq.num_frames = frames;
  seq.positions.resize(frames * seq.num_vertices * 3);
  for (int f = 0; f < frames; ++f) {
    const double len = std::sqrt(1 + 4 + 9.0);
    rots.push_back(rotation({1 / len, 2 / len, 3 / len}, 0.4 * f));
    shifts.push_back({0.05 * f, -0.03 * f, 0.02 * f});
    for (int64_t v = 0; v < seq.num_vertices; ++v)
      for (int i = 0; i < 3; ++i) {
        double x = shifts[f][i];
        for (int j = 0; j < 3; ++j) x += rots[f][3 * i + j] * base.vertices[v][j];
        seq.frame(f)[3 * v + i] = static_cast<float>(x);
      }
  }
  geo::SurfaceSampling opts;
  opts.count = 3000;
  opts.sigma = 0.01;
  const auto ms = geo::sample_motion(seq, opts, 4, "test");
  ASSERT_EQ(ms.frames, frames);
  ASSERT_EQ(ms.points.size(), size_t(frames * 3000 * 3));
  double worst = 0;
  for (int f = 0; f < frames; ++f)
    for (int64_t n = 0; n < 3000; ++n)
      for (int i = 0; i < 3; ++i) {
        double x = shifts[f][i];
        for (int j = 0; j < 3; ++j) x += rots[f][3 * i + j] * ms.points[3 * n + j];
        worst = std::max(worst, std::abs(x - ms.points[(f * 3000 + n) * 3 + i]));
      }
  EXPECT_LT(worst, 1e-5);
  // Frame 0 points are the evaluation on frame 0, and offsets are nonzero for half of them.
  int64_t moved = 0;
  for (float o : ms.surface.offsets) moved += o != 0.f;
  EXPECT_EQ(moved, 1500);
}

TEST(GeometryMotionSamples, FileRoundTrip) {
  dnf::test::TempDir dir;
  auto seq = dnf::MeshSequence::from_meshes({dnf::test::make_sphere(0.5f, 2), dnf::test::make_sphere(0.6f, 2)});
  geo::SurfaceSampling opts;
  opts.count = 500;
  const auto ms = geo::sample_motion(seq, opts, 2, "test");
  dnf::formats::Normalization n;
  n.scale = 2;
  {
    dnf::h5::Writer w(dir.file("m.h5"), dnf::h5::Provenance(), false);
    dnf::formats::write_motion_samples(w, {"ball", n, {0, 1}, ms});
    w.commit();
  }
  const auto r = dnf::formats::read_motion_samples(dir.file("m.h5"));
  EXPECT_EQ(r.source_frames, (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(r.name, "ball");
  EXPECT_EQ(r.normalization.scale, 2);
  EXPECT_EQ(r.samples.frames, 2);
  EXPECT_EQ(r.samples.points, ms.points);
  EXPECT_EQ(r.samples.surface.tri_ids, ms.surface.tri_ids);
  EXPECT_EQ(r.samples.surface.bary, ms.surface.bary);
  EXPECT_EQ(r.samples.surface.offsets, ms.surface.offsets);
}
