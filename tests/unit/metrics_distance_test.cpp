// Chamfer and EMD against their definitions: brute force in double precision, exact assignment,
// hand-computed cases; sampling and normalisation of SPEC 7.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "common/io/random.hpp"
#include "common/metrics/chamfer.hpp"
#include "common/metrics/emd.hpp"
#include "common/metrics/point_cloud.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::metrics;

namespace {
std::vector<float> random_cloud(int64_t n, uint64_t seed, float scale = 1.0f, float shift = 0.0f) {
  dnf::Rng r(seed);
  std::vector<float> p(3 * n);
  for (auto& v : p) v = static_cast<float>((r.uniform() * 2 - 1) * scale + shift);
  return p;
}
}  // namespace

TEST(Chamfer, HandComputedPair) {
  // A = {(0,0,0)}, B = {(1,0,0), (0,2,0)}: A->B nearest 1; B->A mean of 1 and 4.
  const float a[] = {0, 0, 0};
  const float b[] = {1, 0, 0, 0, 2, 0};
  EXPECT_DOUBLE_EQ(chamfer_sq_brute(a, 1, b, 2), 1.0 + 2.5);
  EXPECT_NEAR(chamfer_sq(a, 1, b, 2), 3.5, 1e-6);
}

TEST(Chamfer, MatchesBruteForceOnRandomClouds) {
  // Sizes that are not multiples of the SIMD width or of the 4-row blocks.
  for (auto [na, nb] : std::vector<std::pair<int64_t, int64_t>>{{1, 1}, {7, 33}, {100, 61}, {513, 2048}}) {
    const auto a = random_cloud(na, 11 + na), b = random_cloud(nb, 97 + nb, 0.7f, 0.2f);
    const double ref = chamfer_sq_brute(a.data(), na, b.data(), nb);
    EXPECT_NEAR(chamfer_sq(a.data(), na, b.data(), nb), ref, 1e-6 * std::max(1.0, ref)) << na << " x " << nb;
    EXPECT_NEAR(chamfer_sq(b.data(), nb, a.data(), na), ref, 1e-6 * std::max(1.0, ref));
  }
}

TEST(Chamfer, IdenticalCloudsAreZeroAndSequencesAverageFrames) {
  const auto a = random_cloud(300, 5);
  EXPECT_EQ(chamfer_sq(a.data(), 300, a.data(), 300), 0.0);
  SequenceCloud s1, s2;
  s1.frames = s2.frames = 2;
  s1.points = s2.points = 300;
  s1.xyz = a;
  s1.xyz.insert(s1.xyz.end(), a.begin(), a.end());
  const auto b = random_cloud(300, 6);
  s2.xyz = a;
  s2.xyz.insert(s2.xyz.end(), b.begin(), b.end());
  const double expect = 0.5 * chamfer_sq_brute(a.data(), 300, b.data(), 300);
  EXPECT_NEAR(sequence_chamfer(pack(s1), pack(s2)), expect, 1e-6 * expect);
}

TEST(Emd, AuctionMatchesExactAssignment) {
  for (int64_t n : {1, 5, 40, 120}) {
    const auto a = random_cloud(n, 3 * n), b = random_cloud(n, 7 * n + 1, 0.5f, 0.3f);
    const double exact = emd_exact(a.data(), b.data(), n);
    const double auction = emd_auction(a.data(), b.data(), n, 1e-6);
    EXPECT_GE(auction, exact - 1e-6) << n;
    EXPECT_LE(auction, exact + 1e-5) << n;
  }
}

TEST(Emd, KnownAnswers) {
  // A permutation of the same points: 0. A translated copy: the translation length.
  const auto a = random_cloud(64, 21);
  std::vector<float> perm(a.size()), shifted(a);
  for (int64_t i = 0; i < 64; ++i)
    for (int k = 0; k < 3; ++k) perm[3 * i + k] = a[3 * ((i * 37) % 64) + k];
  for (int64_t i = 0; i < 64; ++i) shifted[3 * i] += 0.01f;  // smaller than any point spacing matters not:
  EXPECT_NEAR(emd_auction(a.data(), perm.data(), 64, 1e-7), 0.0, 1e-6);
  EXPECT_NEAR(emd_exact(a.data(), shifted.data(), 64), 0.01, 1e-6);  // a pure shift is optimal
  EXPECT_NEAR(emd_auction(a.data(), shifted.data(), 64, 1e-7), 0.01, 1e-5);
  // Two points swapped far apart: (0)->(1) and (1)->(0) cost 0 when matched right.
  const float p[] = {0, 0, 0, 1, 0, 0};
  const float q[] = {1, 0, 0, 0, 0, 0};
  EXPECT_NEAR(emd_exact(p, q, 2), 0.0, 1e-12);
  EXPECT_NEAR(emd_auction(p, q, 2), 0.0, 1e-5);
}

TEST(Sampling, AreaWeightedDeterministicOnTheSurface) {
  // A box 2 x 1 x 1: faces x = +-1 have area 1 each; total area 2*(2+2+1) = 10.
  const dnf::Mesh box = dnf::test::make_box(1.0f, 0.5f, 0.5f);
  std::vector<float> v;
  for (const auto& p : box.vertices) v.insert(v.end(), p.begin(), p.end());
  const int64_t n = 20000;
  std::vector<float> s1(3 * n), s2(3 * n);
  sample_surface(v.data(), box.num_vertices(), box.faces, n, 42, s1.data());
  sample_surface(v.data(), box.num_vertices(), box.faces, n, 42, s2.data());
  EXPECT_EQ(s1, s2);
  int64_t on_x_caps = 0;
  for (int64_t i = 0; i < n; ++i) {
    const float x = s1[3 * i], y = s1[3 * i + 1], z = s1[3 * i + 2];
    const bool on = std::abs(std::abs(x) - 1) < 1e-5 || std::abs(std::abs(y) - 0.5) < 1e-5 ||
                    std::abs(std::abs(z) - 0.5) < 1e-5;
    ASSERT_TRUE(on) << x << " " << y << " " << z;
    on_x_caps += std::abs(std::abs(x) - 1) < 1e-5;
  }
  EXPECT_NEAR(static_cast<double>(on_x_caps) / n, 2.0 / 10.0, 0.015);
}

TEST(Sampling, NormalizationCentresFramesAndScalesSequence) {
  dnf::MeshSequence s = dnf::MeshSequence::from_meshes({dnf::test::make_sphere(1.0f, 2), dnf::test::make_sphere(1.0f, 2)});
  for (int64_t v = 0; v < s.num_vertices; ++v) {  // frame 1: twice as large, moved by (5, 0, 0)
    float* p = s.frame(1) + 3 * v;
    p[0] = 2 * p[0] + 5, p[1] *= 2, p[2] *= 2;
  }
  SequenceCloud c = sample_sequence(s, 1000, 7);
  const CloudNormalization n = normalize_sequence(c);
  EXPECT_NEAR(n.centers[1][0], 5.0, 0.1);
  double extent0 = 0, extent1 = 0, mean1 = 0;
  for (int64_t i = 0; i < 1000; ++i)
    for (int k = 0; k < 3; ++k) {
      extent0 = std::max<double>(extent0, std::abs(c.frame(0)[3 * i + k]));
      extent1 = std::max<double>(extent1, std::abs(c.frame(1)[3 * i + k]));
      if (k == 0) mean1 += c.frame(1)[3 * i] / 1000.0;
    }
  EXPECT_NEAR(extent1, 0.95, 1e-5);  // the larger frame sets the one scale
  EXPECT_NEAR(extent0, 0.95 / 2, 0.03);
  EXPECT_NEAR(mean1, 0.0, 1e-5);
}
