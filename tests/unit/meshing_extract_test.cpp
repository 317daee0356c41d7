// Extraction of analytic SDFs through the same path extract uses: accuracy in voxels, sparse ==
// dense with far fewer evaluations, orientation, "no surface", and motion applied per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "common/geometry/topology.hpp"
#include "common/io/error.hpp"
#include "common/io/vdb.hpp"
#include "common/geometry/level_set.hpp"
#include "common/meshing/compare.hpp"
#include "common/meshing/extract.hpp"
#include "common/meshing/sdf_grid.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::meshing;
using dnf::geometry::mesh_level_set;

namespace {
const float kR = 0.55f, kMajor = 0.5f, kMinor = 0.2f;
float sphere(const float* p) { return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - kR; }
float torus(const float* p) {
  const float q = std::sqrt(p[0] * p[0] + p[1] * p[1]) - kMajor;
  return std::sqrt(q * q + p[2] * p[2]) - kMinor;
}
SdfFunction field(float (*f)(const float*)) {
  return [f](const float* xyz, int64_t n, float* out) {
    for (int64_t i = 0; i < n; ++i) out[i] = f(xyz + 3 * i);
  };
}
double signed_volume(const dnf::Mesh& m) {
  double v = 0;
  for (const auto& t : m.faces) {
    const auto &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
  }
  return v;
}
double max_error(const dnf::Mesh& m, float (*f)(const float*)) {
  double e = 0;
  for (const auto& v : m.vertices) e = std::max<double>(e, std::abs(f(v.data())));
  return e;
}
}  // namespace

TEST(Meshing, SphereAndTorusWithinHalfAVoxel) {
  for (auto [name, f] : std::vector<std::pair<std::string, float (*)(const float*)>>{{"sphere", sphere}, {"torus", torus}}) {
    GridOptions opt;
    opt.resolution = 64;
    const SdfGrid g = evaluate_sdf(field(f), opt);
    const dnf::Mesh m = mesh_level_set(*g.grid);
    ASSERT_GT(m.num_faces(), 100) << name;
    EXPECT_LT(max_error(m, f), 0.5 * g.voxel_size) << name;
    const auto topo = dnf::geometry::analyze(m);
    EXPECT_TRUE(topo.closed()) << name;
    EXPECT_TRUE(topo.oriented()) << name;
    EXPECT_EQ(topo.euler(), name == "sphere" ? 2 : 0) << name;
  }
  // Outward orientation: positive signed volume close to the sphere's.
  GridOptions opt;
  opt.resolution = 64;
  const dnf::Mesh m = mesh_level_set(*evaluate_sdf(field(sphere), opt).grid);
  EXPECT_NEAR(signed_volume(m), 4.0 / 3.0 * M_PI * kR * kR * kR, 0.02);
}

TEST(Meshing, SparseEqualsDenseWithFarFewerEvaluations) {
  for (auto f : {sphere, torus}) {
    GridOptions sparse, dense;
    sparse.resolution = dense.resolution = 96;
    sparse.max_threshold = 1.0;  // an unclamped SDF: any stride is exact
    dense.sparse = false;
    const SdfGrid gs = evaluate_sdf(field(f), sparse), gd = evaluate_sdf(field(f), dense);
    EXPECT_EQ(gd.stats.evaluations, 96 * 96 * 96);
    EXPECT_LT(gs.stats.evaluations * 2, gd.stats.evaluations);
    EXPECT_EQ(gs.stats.active_voxels, gd.stats.active_voxels);
    const dnf::Mesh ms = mesh_level_set(*gs.grid), md = mesh_level_set(*gd.grid);
    ASSERT_EQ(ms.num_vertices(), md.num_vertices());
    ASSERT_EQ(ms.num_faces(), md.num_faces());
    double worst = 0;
    for (int64_t v = 0; v < ms.num_vertices(); ++v)
      for (int k = 0; k < 3; ++k) worst = std::max<double>(worst, std::abs(ms.vertices[v][k] - md.vertices[v][k]));
    EXPECT_LT(worst, 1e-4);
  }
}

TEST(Meshing, AutoStrideOnAClampedFieldAt256) {
  // The shape network's field saturates at +-0.1; the auto stride keeps the bound below that.
  GridOptions opt;
  opt.resolution = 256;
  EXPECT_EQ(effective_stride(opt), 8);
  opt.resolution = 128;
  EXPECT_EQ(effective_stride(opt), 2);
  opt.resolution = 256;
  auto clamped = [](const float* xyz, int64_t n, float* out) {
    for (int64_t i = 0; i < n; ++i) out[i] = std::max(-0.1f, std::min(0.1f, sphere(xyz + 3 * i)));
  };
  const SdfGrid g = evaluate_sdf(clamped, opt);
  EXPECT_EQ(g.stats.dense_evaluations, 256 * 256 * 256);
  EXPECT_EQ(g.stats.evaluations, g.stats.coarse_evaluations + g.stats.fine_evaluations);
  EXPECT_LT(g.stats.evaluations, g.stats.dense_evaluations / 6);
  EXPECT_LT(max_error(mesh_level_set(*g.grid), sphere), 0.5 * g.voxel_size);
}

TEST(Meshing, NoSurfaceIsAnInputError) {
  GridOptions opt;
  opt.resolution = 24;
  opt.where = "sample7";
  auto outside = [](const float*, int64_t n, float* out) { std::fill(out, out + n, 0.3f); };
  try {
    evaluate_sdf(outside, opt);
    FAIL() << "expected InputError";
  } catch (const dnf::InputError& e) {
    EXPECT_EQ(e.code(), 3);
    EXPECT_NE(std::string(e.what()).find("no surface"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sample7"), std::string::npos);
  }
}

TEST(Meshing, MotionMovesEveryVertexPerFrameAndLevelSetRoundTrips) {
  GridOptions opt;
  opt.resolution = 32;
  std::vector<PointMap> frames;
  for (int f = 0; f < 3; ++f)
    frames.push_back([f](const float* xyz, int64_t n, float* out) {
      for (int64_t i = 0; i < 3 * n; ++i) out[i] = xyz[i] + (i % 3 == 0 ? 0.1f * f : 0.0f);
    });
  Extracted e = extract_sequence(field(sphere), frames, opt);
  ASSERT_EQ(e.sequence.num_frames, 3);
  for (int64_t v = 0; v < e.sequence.num_vertices; ++v) {
    EXPECT_NEAR(e.sequence.frame(2)[3 * v] - e.sequence.frame(0)[3 * v], 0.2f, 1e-6);
    EXPECT_EQ(e.sequence.frame(2)[3 * v + 1], e.sequence.frame(0)[3 * v + 1]);
  }
  denormalize(e.sequence, {1.0, 2.0, 3.0}, 0.5);  // x / 0.5 + t
  const dnf::Vec3f p = e.sequence.vertex(0, 0);
  EXPECT_NEAR(std::sqrt((p[0] - 1) * (p[0] - 1) + (p[1] - 2) * (p[1] - 2) + (p[2] - 3) * (p[2] - 3)), 2 * kR, 0.05);

  dnf::test::TempDir dir;
  dnf::h5::Provenance prov;
  prov.format = "dnf.level-set";
  dnf::io::write_level_set(dir.file("s.vdb"), e.level_set.grid, prov, false);
  const auto back = dnf::io::read_level_set(dir.file("s.vdb"));
  EXPECT_EQ(back.grid->activeVoxelCount(), e.level_set.grid->activeVoxelCount());
  EXPECT_NEAR(back.grid->voxelSize()[0], 2.0 / 31, 1e-9);
}

TEST(Meshing, VertexHausdorff) {
  const dnf::Mesh a = dnf::test::make_sphere(0.5f, 3);
  dnf::Mesh b = a;
  EXPECT_EQ(vertex_hausdorff(a, b), 0.0);
  b.vertices[17][0] += 0.03f;  // one vertex moved: its distance to the nearest of a's vertices
  const double moved = vertex_hausdorff(a, b);
  EXPECT_GT(moved, 0.0);
  EXPECT_LE(moved, 0.03 + 1e-6);
  for (auto& v : b.vertices) v[1] += 2.0f;  // far apart
  EXPECT_NEAR(vertex_hausdorff(a, b), 2.0, 0.03);
}
