// Signed distances, winding-number signs and level sets against closed-form SDFs of the analytic
// fixtures (sphere, torus, box), including a holed, a self-intersecting and a partly flipped mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <tbb/global_control.h>

#include "common/geometry/level_set.hpp"
#include "common/io/random.hpp"
#include "common/formats/samples.hpp"
#include "common/geometry/sdf_samples.hpp"
#include "common/geometry/winding.hpp"
#include "common/io/error.hpp"
#include "tests/unit/test_util.hpp"

namespace geo = dnf::geometry;
using P = std::array<double, 3>;
using Sdf = std::function<double(const P&)>;

namespace {

double length(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }

Sdf sphere_sdf(double r) {
  return [r](const P& p) { return length(p[0], p[1], p[2]) - r; };
}
Sdf torus_sdf(double major, double minor) {  // around z, like make_torus
  return [=](const P& p) { return std::hypot(std::hypot(p[0], p[1]) - major, p[2]) - minor; };
}
Sdf box_sdf(double hx, double hy, double hz) {
  return [=](const P& p) {
    const double qx = std::abs(p[0]) - hx, qy = std::abs(p[1]) - hy, qz = std::abs(p[2]) - hz;
    return length(std::max(qx, 0.0), std::max(qy, 0.0), std::max(qz, 0.0)) + std::min(std::max(qx, std::max(qy, qz)), 0.0);
  };
}

struct Fixture {
  const char* name;
  dnf::Mesh mesh;
  Sdf sdf;
};

std::vector<Fixture> fixtures() {
  return {{"sphere", dnf::test::make_sphere(0.7f, 4), sphere_sdf(0.7)},
          {"torus", dnf::test::make_torus(0.6f, 0.25f, 96, 48), torus_sdf(0.6, 0.25)},
          {"box", dnf::test::make_box(0.8f, 0.5f, 0.3f), box_sdf(0.8, 0.5, 0.3)}};
}

const float* data(const dnf::Mesh& m) { return m.vertices[0].data(); }

geo::SdfSamples bake(const dnf::Mesh& m, int64_t uniform, int64_t near, uint64_t seed = 7) {
  const geo::SignedDistance sd(m);
  geo::SdfSampling s;
  s.uniform = uniform;
  s.near = near;
  s.near_dist = 0.02;
  return geo::sample_sdf(data(m), m.num_vertices(), m.faces, sd, s, seed, "test");
}

// A sphere with the triangles whose centroid is within `radius` of `at` removed: a small hole.
dnf::Mesh punch_hole(dnf::Mesh m, const P& at, double radius) {
  std::vector<dnf::Tri> kept;
  for (const auto& t : m.faces) {
    P c{0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[d] += m.vertices[t[k]][d] / 3.0;
    if (length(c[0] - at[0], c[1] - at[1], c[2] - at[2]) > radius) kept.push_back(t);
  }
  m.faces = kept;
  return m;
}

dnf::Mesh concatenate(const dnf::Mesh& a, dnf::Mesh b) {
  dnf::Mesh m = a;
  const int32_t off = static_cast<int32_t>(a.vertices.size());
  m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.faces) m.faces.push_back({t[0] + off, t[1] + off, t[2] + off});
  return m;
}

dnf::Mesh translate(dnf::Mesh m, float dx) {
  for (auto& v : m.vertices) v[0] += dx;
  return m;
}

}  // namespace

TEST(GeometryWinding, SolidAngleOfAnOctantIsAnEighthOfTheSphere) {
  const double a[3] = {1, 0, 0}, b[3] = {0, 1, 0}, c[3] = {0, 0, 1};
  EXPECT_NEAR(geo::solid_angle(a, b, c), 4 * M_PI / 8, 1e-12);
  EXPECT_NEAR(geo::solid_angle(a, c, b), -4 * M_PI / 8, 1e-12);
}

TEST(GeometryWinding, FastMatchesExactOnFixtures) {
  for (const auto& f : fixtures()) {
    const geo::WindingNumber w(f.mesh);
    dnf::Rng rng(3);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
      const P p{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      worst = std::max(worst, std::abs(w(p) - w.exact(p)));
      if (std::abs(f.sdf(p)) > 0.01) {
        EXPECT_EQ(w.inside(p), f.sdf(p) < 0) << f.name;
      }
    }
    EXPECT_LT(worst, 0.08) << f.name;
  }
}

TEST(GeometryWinding, OneInsideZeroOutsideAndDegenerateTrianglesIgnored) {
  auto m = dnf::test::make_sphere(0.7f, 3);
  const geo::WindingNumber clean(m);
  // Degenerate triangles (a repeated vertex; three collinear points on the z axis) add nothing.
  m.vertices.push_back({0.f, 0.f, 0.1f});
  m.vertices.push_back({0.f, 0.f, 0.2f});
  m.vertices.push_back({0.f, 0.f, 0.4f});
  const int32_t a = int32_t(m.vertices.size()) - 3;
  m.faces.push_back({a, a, a + 1});
  m.faces.push_back({a, a + 1, a + 2});
  const geo::WindingNumber noisy(m);
  for (const P& p : {P{0, 0, 0}, P{0.2, 0.4, 0.6}, P{0.05, 0, 0.3}, P{0.5, -0.3, 0.1}, P{2, 0, 0}, P{0, -0.9, 0.2}}) {
    EXPECT_NEAR(noisy.exact(p), clean.exact(p), 1e-12);
    EXPECT_NEAR(clean.exact(p), length(p[0], p[1], p[2]) < 0.7 ? 1.0 : 0.0, 1e-9);
    EXPECT_NEAR(clean(p), clean.exact(p), 0.08);
    EXPECT_EQ(noisy.inside(p), length(p[0], p[1], p[2]) < 0.7);
  }
}

TEST(GeometrySdf, SamplesMatchClosedFormWithinHalfAVoxel) {
  const double voxel = 2.0 / 128;  // the demo resolution
  for (const auto& f : fixtures()) {
    const auto s = bake(f.mesh, 4000, 12000);
    ASSERT_EQ(s.size(), 16000);
    int64_t near_checked = 0, far_checked = 0;
    for (int64_t i = 0; i < s.size(); ++i) {
      const P p{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
      const double truth = f.sdf(p);
      if (std::abs(truth) < 0.1) {
        EXPECT_NEAR(s.sdf[i], truth, 0.5 * voxel) << f.name << " sample " << i;
        ++near_checked;
      }
      if (std::abs(truth) > voxel) {
        ASSERT_EQ(s.sdf[i] < 0, truth < 0) << f.name << " sample " << i << " at " << p[0] << " " << p[1] << " " << p[2];
        ++far_checked;
      }
    }
    EXPECT_GT(near_checked, 12000) << f.name;
    EXPECT_GT(far_checked, 3000) << f.name;
  }
}

TEST(GeometrySdf, UniformSamplesAreUniformInTheBox) {
  const auto m = dnf::test::make_sphere(0.5f, 2);
  const auto s = bake(m, 40000, 0);
  for (int d = 0; d < 3; ++d) {
    double mean = 0, var = 0;
    for (int64_t i = 0; i < s.size(); ++i) mean += s.points[3 * i + d];
    mean /= s.size();
    for (int64_t i = 0; i < s.size(); ++i) var += std::pow(s.points[3 * i + d] - mean, 2);
    var /= s.size();
    // U[-1, 1]: mean 0, variance 1/3; standard errors 0.003 and 0.0015.
    EXPECT_NEAR(mean, 0.0, 0.015) << "axis " << d;
    EXPECT_NEAR(var, 1.0 / 3.0, 0.008) << "axis " << d;
  }
  for (uint8_t k : s.kind) EXPECT_EQ(k, geo::kUniformSample);
}

TEST(GeometrySdf, NearSamplesLieWithinTheBand) {
  for (const auto& f : fixtures()) {
    const auto s = bake(f.mesh, 100, 8000);
    double largest = 0;
    for (int64_t i = 0; i < s.size(); ++i) {
      if (s.kind[i] != geo::kNearSample) continue;
      EXPECT_LE(std::abs(s.sdf[i]), 0.02 + 1e-6) << f.name;
      largest = std::max(largest, double(std::abs(s.sdf[i])));
    }
    EXPECT_GT(largest, 0.012) << f.name << ": the band is used, not only the surface";
    EXPECT_EQ(s.kind.front(), geo::kUniformSample);
    EXPECT_EQ(s.kind.back(), geo::kNearSample);
  }
}

TEST(GeometrySdf, SameBytesForAnyThreadCount) {
  const auto fx = fixtures();
  const auto& m = fx[1].mesh;
  geo::SdfSamples one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = bake(m, 5000, 9000, 11);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 4);
    two = bake(m, 5000, 9000, 11);
  }
  EXPECT_EQ(one.points, two.points);
  EXPECT_EQ(one.sdf, two.sdf);
  EXPECT_EQ(one.kind, two.kind);
  const auto other = bake(m, 5000, 9000, 12);
  EXPECT_NE(one.points, other.points);
}

// Signs measured against the repaired shape (the full sphere), away from the defect.
TEST(GeometrySdf, HoledSphereKeepsSignsAwayFromTheHole) {
  const auto full = dnf::test::make_sphere(0.7f, 4);
  const P hole{0.0, 0.0, 0.7};
  const auto holed = punch_hole(full, hole, 0.08);
  ASSERT_LT(holed.faces.size(), full.faces.size());
  ASSERT_GT(holed.faces.size(), full.faces.size() - 60);
  const auto truth = sphere_sdf(0.7);
  const auto s = bake(holed, 20000, 20000);
  const double voxel = 2.0 / 128;
  int64_t checked = 0;
  for (int64_t i = 0; i < s.size(); ++i) {
    const P p{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    if (length(p[0] - hole[0], p[1] - hole[1], p[2] - hole[2]) < 0.25 || std::abs(truth(p)) < voxel) continue;
    ASSERT_EQ(s.sdf[i] < 0, truth(p) < 0) << "sample " << i;
    ++checked;
  }
  EXPECT_GT(checked, 18000);
}

// Two overlapping spheres in one mesh (triangles cross each other, the overlap has winding
// number 2): the sign must follow the union.
TEST(GeometrySdf, SelfIntersectingMeshHasSignsOfTheUnion) {
  const auto a = dnf::test::make_sphere(0.5f, 4);
  const auto m = concatenate(translate(a, -0.3f), translate(a, 0.3f));
  auto truth = [](const P& p) {
    return std::min(length(p[0] + 0.3, p[1], p[2]), length(p[0] - 0.3, p[1], p[2])) - 0.5;
  };
  const auto s = bake(m, 20000, 20000);
  const double voxel = 2.0 / 128;
  int64_t checked = 0, in_overlap = 0;
  for (int64_t i = 0; i < s.size(); ++i) {
    const P p{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    if (std::abs(truth(p)) < voxel) continue;
    // The buried parts of each sphere are surface of the mesh but not of the union; skip points
    // near them (their unsigned distance is to the buried triangles).
    const double da = length(p[0] + 0.3, p[1], p[2]) - 0.5, db = length(p[0] - 0.3, p[1], p[2]) - 0.5;
    if (std::abs(da) < voxel || std::abs(db) < voxel) continue;
    ASSERT_EQ(s.sdf[i] < 0, truth(p) < 0) << "sample " << i;
    ++checked;
    in_overlap += da < 0 && db < 0;
  }
  EXPECT_GT(checked, 18000);
  EXPECT_GT(in_overlap, 200);
}

// A few flipped triangles (bad winding order) only disturb the sign right next to them.
TEST(GeometrySdf, FlippedTrianglesOnlyMatterLocally) {
  auto m = dnf::test::make_sphere(0.7f, 4);
  std::vector<P> flipped;
  for (size_t i = 0; i < m.faces.size(); i += 97) {
    std::swap(m.faces[i][1], m.faces[i][2]);
    P c{0, 0, 0};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) c[d] += m.vertices[m.faces[i][k]][d] / 3.0;
    flipped.push_back(c);
  }
  const auto truth = sphere_sdf(0.7);
  const auto s = bake(m, 20000, 20000);
  int64_t checked = 0;
  for (int64_t i = 0; i < s.size(); ++i) {
    const P p{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    bool near_defect = false;
    for (const auto& c : flipped) near_defect |= length(p[0] - c[0], p[1] - c[1], p[2] - c[2]) < 0.1;
    if (near_defect || std::abs(truth(p)) < 2.0 / 128) continue;
    ASSERT_EQ(s.sdf[i] < 0, truth(p) < 0) << "sample " << i;
    ++checked;
  }
  EXPECT_GT(checked, 20000);
}

// A mesh oriented inward everywhere (winding number -1 inside) still gets the right signs.
TEST(GeometrySdf, InwardOrientedMeshGetsTheSameSigns) {
  auto m = dnf::test::make_torus(0.6f, 0.25f, 64, 32);
  for (auto& t : m.faces) std::swap(t[1], t[2]);
  const auto truth = torus_sdf(0.6, 0.25);
  const auto s = bake(m, 10000, 10000);
  for (int64_t i = 0; i < s.size(); ++i) {
    const P p{s.points[3 * i], s.points[3 * i + 1], s.points[3 * i + 2]};
    if (std::abs(truth(p)) > 2.0 / 128) {
      ASSERT_EQ(s.sdf[i] < 0, truth(p) < 0) << "sample " << i;
    }
  }
}

TEST(GeometryLevelSet, GridMatchesClosedFormAndHasTheBand) {
  const int resolution = 64;
  const double voxel = 2.0 / resolution, band = 0.1;
  for (const auto& f : fixtures()) {
    const geo::SignedDistance sd(f.mesh);
    auto grid = geo::bake_level_set(data(f.mesh), f.mesh.num_vertices(), f.mesh.faces, sd.distance(), sd.winding(),
                                    resolution, band);
    ASSERT_TRUE(grid);
    EXPECT_EQ(grid->getGridClass(), openvdb::GRID_LEVEL_SET);
    EXPECT_NEAR(grid->voxelSize()[0], voxel, 1e-12);
    EXPECT_GE(grid->background(), band);
    int64_t active = 0;
    for (auto it = grid->tree().cbeginValueOn(); it; ++it) {
      const auto wpos = grid->indexToWorld(it.getCoord());
      const P p{wpos.x(), wpos.y(), wpos.z()};
      const double truth = f.sdf(p);
      if (std::abs(truth) < band) {
        EXPECT_NEAR(*it, truth, 0.5 * voxel) << f.name;
      }
      if (std::abs(truth) > voxel) {
        ASSERT_EQ(*it < 0, truth < 0) << f.name;
      }
      ++active;
    }
    EXPECT_GT(active, 1000) << f.name;
    // Every voxel within the band is active (so the band is at least `band` wide), and voxel
    // (i, j, k) sits at -1 + (i + 0.5) * voxel.
    auto acc = grid->getConstAccessor();
    dnf::Rng rng(5);
    int64_t in_band = 0;
    for (int i = 0; i < 20000; ++i) {
      const openvdb::Coord c(int(rng.uniform() * resolution), int(rng.uniform() * resolution), int(rng.uniform() * resolution));
      const P p{-1 + (c.x() + 0.5) * voxel, -1 + (c.y() + 0.5) * voxel, -1 + (c.z() + 0.5) * voxel};
      const double truth = f.sdf(p);
      if (std::abs(truth) < band) {
        EXPECT_TRUE(acc.isValueOn(c)) << f.name;
        ++in_band;
      } else {
        // Outside the band: the background with the right sign (flood fill).
        EXPECT_EQ(acc.getValue(c) < 0, truth < 0) << f.name;
      }
    }
    EXPECT_GT(in_band, 100) << f.name;
  }
}

TEST(GeometrySdf, FileRoundTripAndReaderChecks) {
  dnf::test::TempDir dir;
  const auto m = fixtures()[0].mesh;
  const auto s = bake(m, 300, 700);
  dnf::formats::Normalization n;
  n.translation = {1, 2, 3};
  n.scale = 0.5;
  {
    dnf::h5::Writer w(dir.file("s.h5"), dnf::h5::Provenance(), false);
    dnf::formats::write_sdf_samples(w, {"ball", n, 64, 0.02, s});
    w.commit();
    const dnf::h5::Reader check(dir.file("s.h5"));
    EXPECT_EQ(check.attr("", "uniform_count"), 300);
    EXPECT_EQ(check.attr("", "near_count"), 700);
  }
  const auto r = dnf::formats::read_sdf_samples(dir.file("s.h5"));
  EXPECT_EQ(r.name, "ball");
  EXPECT_EQ(r.resolution, 64);
  EXPECT_EQ(r.normalization.translation, n.translation);
  EXPECT_EQ(r.normalization.scale, 0.5);
  EXPECT_EQ(r.samples.points, s.points);
  EXPECT_EQ(r.samples.sdf, s.sdf);
  EXPECT_EQ(r.samples.kind, s.kind);
  {
    dnf::h5::Provenance prov;
    prov.format = "dnf.motion-samples";
    dnf::h5::Writer w(dir.file("wrong.h5"), prov, false);
    w.write("points", s.points.data(), {s.size(), 3});
    w.commit();
  }
  EXPECT_THROW(dnf::formats::read_sdf_samples(dir.file("wrong.h5")), dnf::InputError);
}
