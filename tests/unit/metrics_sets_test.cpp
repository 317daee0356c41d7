// MMD / COV / 1-NNA on sets with known answers, and the whole evaluate path on mesh sequences.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/io/random.hpp"
#include "common/metrics/evaluate.hpp"
#include "common/metrics/set_metrics.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::metrics;

namespace {
DistanceMatrix matrix(int64_t r, int64_t c, std::vector<double> d) { return DistanceMatrix{r, c, std::move(d)}; }

// A 4-frame sequence of a sphere (radius r, subdivisions sub) breathing by `amp`.
dnf::MeshSequence breathing_sphere(float r, float amp, int sub = 2) {
  std::vector<dnf::Mesh> frames;
  for (int f = 0; f < 4; ++f) frames.push_back(dnf::test::make_sphere(r * (1 + amp * f), sub));
  return dnf::MeshSequence::from_meshes(frames);
}
dnf::MeshSequence stretched(dnf::MeshSequence s, float sx) {
  for (int64_t i = 0; i < s.num_frames * s.num_vertices; ++i) s.positions[3 * i] *= sx;
  return s;
}
}  // namespace

TEST(SetMetrics, HandComputedMmdCov) {
  // 2 samples x 3 references.
  const auto sr = matrix(2, 3, {1, 5, 9, 4, 2, 3});
  const MmdCov m = mmd_cov(sr);
  EXPECT_DOUBLE_EQ(m.mmd, (1 + 2 + 3) / 3.0);
  EXPECT_EQ(m.covered, 2);  // sample 0 -> ref 0, sample 1 -> ref 1
  EXPECT_DOUBLE_EQ(m.cov, 2.0 / 3.0);
  EXPECT_EQ(m.nearest_reference, (std::vector<int64_t>{0, 1}));
}

TEST(SetMetrics, CovTieGoesToLowestIndex) {
  const MmdCov m = mmd_cov(matrix(1, 3, {2, 1, 1}));
  EXPECT_EQ(m.nearest_reference[0], 1);
  EXPECT_EQ(m.covered, 1);
}

TEST(SetMetrics, OneNnaFarApartIsOneAndCopiesAreZero) {
  // Two clusters: references near 0, samples near 100.
  const int64_t n = 5;
  DistanceMatrix rr{n, n, std::vector<double>(n * n, 1.0)}, ss = rr, sr{n, n, std::vector<double>(n * n, 100.0)};
  for (int64_t i = 0; i < n; ++i) rr.d[i * n + i] = ss.d[i * n + i] = 0;
  EXPECT_DOUBLE_EQ(one_nna(rr, ss, sr).accuracy, 1.0);
  // Exact copies: each item's unique nearest neighbour is its copy in the other set.
  for (int64_t i = 0; i < n; ++i) sr.d[i * n + i] = 0;
  const OneNna c = one_nna(rr, ss, sr);
  EXPECT_DOUBLE_EQ(c.accuracy, 0.0);
  EXPECT_EQ(c.tied_items, 0);
}

TEST(SetMetrics, OneNnaAllTiedIsNearHalf) {
  // Every distance equal (n identical sequences on each side): tied neighbours count as the
  // fraction with the item's label: (n - 1) / (2n - 1).
  const int64_t n = 10;
  DistanceMatrix rr{n, n, std::vector<double>(n * n, 0.0)}, ss = rr, sr = rr;
  const OneNna r = one_nna(rr, ss, sr);
  EXPECT_DOUBLE_EQ(r.accuracy, 9.0 / 19.0);
  EXPECT_EQ(r.tied_items, 2 * n);
  const MmdCov m = mmd_cov(sr);
  EXPECT_EQ(m.mmd, 0.0);
}

TEST(Evaluate, IdenticalSetsAndFarApartSets) {
  std::vector<dnf::MeshSequence> a, far;
  std::vector<std::string> names, paths;
  for (int i = 0; i < 6; ++i) {
    a.push_back(stretched(breathing_sphere(1.0f, 0.05f * i), 1.0f + 0.3f * i));
    far.push_back(stretched(breathing_sphere(1.0f, 0.1f), 6.0f + i));  // needles: unlike any of a
    names.push_back("s" + std::to_string(i));
    paths.push_back("s" + std::to_string(i) + ".anime");
  }
  EvaluateOptions opt;
  opt.points = 256;
  const PreparedSet ref = prepare_set(a, names, paths, opt);
  const PreparedSet same = prepare_set(a, names, paths, opt);
  const auto j = evaluate_sets(same, ref, PreparedSet{}, opt);
  EXPECT_EQ(j["MMD-CD"].get<double>(), 0.0);
  EXPECT_EQ(j["COV-CD"].get<double>(), 1.0);
  EXPECT_EQ(j["1-NNA-CD"].get<double>(), 0.0);  // copies: see set_metrics.hpp
  EXPECT_EQ(j["points"], 256);
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["counts"]["generated"], 6);
  EXPECT_EQ(j["per_sample"][3]["nearest_reference"], "s3");

  const PreparedSet gen_far = prepare_set(far, names, paths, opt);
  const auto k = evaluate_sets(gen_far, ref, ref, opt);
  EXPECT_GT(k["MMD-CD"].get<double>(), 0.01);
  EXPECT_EQ(k["1-NNA-CD"].get<double>(), 1.0);
  EXPECT_EQ(k["copy_report"]["likely_copies"], 0);
  // Samples that copy the training set are flagged: held-out references (a different set)
  // never come that close to it.
  std::vector<dnf::MeshSequence> held_out;
  for (int i = 0; i < 6; ++i) held_out.push_back(stretched(breathing_sphere(1.0f, 0.05f * i + 0.02f), 1.15f + 0.3f * i));
  const PreparedSet test = prepare_set(held_out, names, paths, opt);
  const auto c = evaluate_sets(same, test, ref, opt);
  EXPECT_EQ(c["copy_report"]["likely_copies"], 6);
  // Six samples that copy six distinct training sequences spread over all six; six draws from
  // six with replacement reach 6 (1 - (5/6)^6) = 3.99 on average.
  EXPECT_EQ(c["spread"]["distinct_nearest_train"], 6);
  EXPECT_NEAR(c["spread"]["expected_for_training_draws"].get<double>(), 6 * (1 - std::pow(5.0 / 6.0, 6)), 1e-12);
  // Six copies of one training sequence bunch on it.
  const PreparedSet one = prepare_set(std::vector<dnf::MeshSequence>(6, a[2]), names, paths, opt);
  EXPECT_EQ(evaluate_sets(one, test, ref, opt)["spread"]["distinct_nearest_train"], 1);
  EXPECT_EQ(c["per_sample"][2]["nearest_train"], "s2");
  EXPECT_EQ(c["per_sample"][2]["nearest_train_cd"].get<double>(), 0.0);
}

TEST(Evaluate, TrainDrawsScoreTheTrainingDataAsIfItWereTheSamples) {
  std::vector<dnf::MeshSequence> a;
  std::vector<std::string> names, paths;
  for (int i = 0; i < 6; ++i) {
    a.push_back(stretched(breathing_sphere(1.0f, 0.05f * i), 1.0f + 0.3f * i));
    names.push_back("s" + std::to_string(i));
    paths.push_back("s" + std::to_string(i) + ".anime");
  }
  EvaluateOptions opt;
  opt.points = 128;
  opt.bootstrap = 0;
  opt.train_draws = 50;
  const PreparedSet ref = prepare_set(a, names, paths, opt);
  // Training set = the references, 6 samples: every draw is the whole reference set, a copy.
  const auto j = evaluate_sets(ref, ref, ref, opt);
  const auto& d = j["train_draws"];
  ASSERT_TRUE(d.contains("draws")) << d.dump();
  EXPECT_EQ(d["draws"], 50);
  EXPECT_EQ(d["size"], 6);
  EXPECT_EQ(d["MMD-CD"]["mean"].get<double>(), 0.0);
  EXPECT_EQ(d["COV-CD"]["mean"].get<double>(), 1.0);
  EXPECT_EQ(d["1-NNA-CD"]["mean"].get<double>(), 0.0);
  EXPECT_EQ(d["COV-CD"]["sd"].get<double>(), 0.0);
  EXPECT_NEAR(d["amplitude_ratio"]["mean"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(d["step_ratio"]["mean"].get<double>(), 1.0, 1e-12);
  // Three samples: each draw is 3 of the 6 references exactly, so it covers exactly half of them,
  // and which half changes from draw to draw (MMD moves, COV does not).
  std::vector<dnf::MeshSequence> three(a.begin(), a.begin() + 3);
  const PreparedSet gen3 = prepare_set(three, {"g0", "g1", "g2"}, {"g0", "g1", "g2"}, opt);
  const auto k = evaluate_sets(gen3, ref, ref, opt);
  EXPECT_EQ(k["train_draws"]["size"], 3);
  EXPECT_EQ(k["train_draws"]["COV-CD"]["mean"].get<double>(), 0.5);
  EXPECT_EQ(k["train_draws"]["COV-CD"]["sd"].get<double>(), 0.0);
  EXPECT_GT(k["train_draws"]["MMD-CD"]["sd"].get<double>(), 0.0);
  const auto range = k["train_draws"]["MMD-CD"]["range"];
  EXPECT_LE(range[0].get<double>(), k["train_draws"]["MMD-CD"]["mean"].get<double>());
  EXPECT_GE(range[1].get<double>(), k["train_draws"]["MMD-CD"]["mean"].get<double>());
  // The same seed gives the same draws.
  EXPECT_EQ(evaluate_sets(gen3, ref, ref, opt)["train_draws"], k["train_draws"]);
  // Fewer training sequences than samples: no draw of that size, said so, not an error.
  const auto s = evaluate_sets(ref, ref, gen3, opt);
  EXPECT_TRUE(s["train_draws"].contains("skipped")) << s["train_draws"].dump();
  // Without the option there is no baseline.
  opt.train_draws = 0;
  EXPECT_FALSE(evaluate_sets(gen3, ref, ref, opt).contains("train_draws"));
}

TEST(Evaluate, SameDistributionGivesOneNnaNearHalf) {
  // Two independent draws of the same family: 1-NNA should sit near 50% (loose bound: 24+24 items).
  auto draw = [](uint64_t seed) {
    dnf::Rng r(seed);
    std::vector<dnf::MeshSequence> s;
    for (int i = 0; i < 24; ++i) s.push_back(stretched(breathing_sphere(1.0f, 0.1f, 1), 1.0f + 2.0f * r.uniform()));
    return s;
  };
  std::vector<std::string> names(24, "x"), paths(24, "x.anime");
  EvaluateOptions opt;
  opt.points = 128;
  const auto g = prepare_set(draw(1), names, paths, opt), r = prepare_set(draw(2), names, paths, opt);
  const auto j = evaluate_sets(g, r, PreparedSet{}, opt);
  EXPECT_GT(j["1-NNA-CD"].get<double>(), 0.25);
  EXPECT_LT(j["1-NNA-CD"].get<double>(), 0.75);
}

TEST(Evaluate, EmdMetricsBehindTheFlag) {
  std::vector<dnf::MeshSequence> a;
  std::vector<std::string> names, paths;
  for (int i = 0; i < 3; ++i) {
    a.push_back(stretched(breathing_sphere(1.0f, 0.05f), 1.0f + 0.5f * i));
    names.push_back("s" + std::to_string(i));
    paths.push_back("s.anime");
  }
  EvaluateOptions opt;
  opt.points = 64;
  opt.emd = true;
  const auto s = prepare_set(a, names, paths, opt);
  const auto j = evaluate_sets(s, s, PreparedSet{}, opt);
  EXPECT_NEAR(j["MMD-EMD"].get<double>(), 0.0, 1e-4);
  EXPECT_EQ(j["COV-EMD"].get<double>(), 1.0);
  EXPECT_TRUE(j.contains("1-NNA-EMD"));
}

TEST(Evaluate, CountsTheMeshComponentsOfEverySequence) {
  // A sequence of two spheres side by side (a body and a loose blob) beside one-sphere sequences.
  auto two_spheres = [] {
    std::vector<dnf::Mesh> frames;
    for (int f = 0; f < 4; ++f) {
      dnf::Mesh a = dnf::test::make_sphere(1.0f + 0.02f * f, 2), b = dnf::test::make_sphere(0.3f, 1);
      const int32_t base = int32_t(a.vertices.size());
      for (auto v : b.vertices) a.vertices.push_back({v[0] + 3.0f, v[1], v[2]});
      for (auto t : b.faces) a.faces.push_back({t[0] + base, t[1] + base, t[2] + base});
      frames.push_back(a);
    }
    return dnf::MeshSequence::from_meshes(frames);
  };
  std::vector<dnf::MeshSequence> gen = {breathing_sphere(1.0f, 0.02f), two_spheres(), two_spheres(),
                                        breathing_sphere(1.0f, 0.04f)};
  std::vector<dnf::MeshSequence> ref = {breathing_sphere(1.0f, 0.03f), breathing_sphere(1.0f, 0.05f)};
  EvaluateOptions opt;
  opt.points = 128;
  const auto j = evaluate_sets(prepare_set(gen, {"a", "b", "c", "d"}, {"a", "b", "c", "d"}, opt),
                               prepare_set(ref, {"r", "s"}, {"r", "s"}, opt), PreparedSet{}, opt);
  EXPECT_EQ(j["per_sample"][0]["components"], 1);
  EXPECT_EQ(j["per_sample"][1]["components"], 2);
  EXPECT_EQ(j["references"][1]["components"], 1);
  EXPECT_DOUBLE_EQ(j["motion"]["generated"]["one_component"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["motion"]["reference"]["one_component"].get<double>(), 1.0);
}
