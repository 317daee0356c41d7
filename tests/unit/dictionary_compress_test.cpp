// svd-compress end to end: the full-rank round trip through the written file and the
// evaluation API, the method's claim on analytic shapes (fine-tuned per-instance coefficients
// beat the code-only field), bad inputs, and interrupt + resume.
#include <algorithm>
#include <csignal>
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/dictionary/compress.hpp"
#include "common/dictionary/evaluate.hpp"
#include "common/formats/dictionary_file.hpp"
#include "common/formats/samples.hpp"
#include "common/io/error.hpp"
#include "common/io/h5.hpp"
#include "common/nn/fit.hpp"
#include "tests/unit/dictionary_fixtures.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf;
using namespace dnf::dictionary;

namespace {

using Sdf = std::function<double(double, double, double)>;

double sphere(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z) - 0.55; }
double box(double x, double y, double z) {
  const double qx = std::abs(x) - 0.5, qy = std::abs(y) - 0.35, qz = std::abs(z) - 0.4;
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
  return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max(qx, std::max(qy, qz)), 0.0);
}
double torus(double x, double y, double z) {
  const double q = std::sqrt(x * x + y * y) - 0.5;
  return std::sqrt(q * q + z * z) - 0.2;
}
double capsule(double x, double y, double z) {
  const double c = std::clamp(z, -0.4, 0.4);
  return std::sqrt(x * x + y * y + (z - c) * (z - c)) - 0.3;
}

// `uniform` points in [-1, 1]^3 (kind 0) and `near` points with |sdf| < band (kind 1).
void write_sdf_samples(const std::string& path, const std::string& name, const Sdf& f, int uniform, int near,
                       uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<float> pts, sdf;
  std::vector<uint8_t> kind;
  int nu = 0, nn = 0;
  while (nu < uniform || nn < near) {
    const double x = u(rng), y = u(rng), z = u(rng), d = f(x, y, z);
    if (nu < uniform) {
      ++nu;
      kind.push_back(0);
    } else if (std::abs(d) < 0.03 && nn < near) {
      ++nn;
      kind.push_back(1);
    } else {
      continue;
    }
    pts.insert(pts.end(), {float(x), float(y), float(z)});
    sdf.push_back(float(d));
  }
  h5::Writer w(path, test::provenance("", "dictionary_compress_test"), true);
  formats::SdfSamplesFile file;
  file.name = name;
  file.samples = {pts, sdf, kind};
  formats::write_sdf_samples(w, file);
  w.commit();
}

// SDF samples of a sphere, a box and a torus as instances 0-2 of `f` (`n` uniform and `n` near
// points each) in dir/s0.h5 .. s2.h5; their paths, in that order.
std::vector<std::string> write_three_shapes(const test::TempDir& dir, const test::SmallField& f, int n) {
  const Sdf fs[3] = {sphere, box, torus};
  std::vector<std::string> samples;
  for (int i = 0; i < 3; ++i) {
    samples.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(samples.back(), f.names[i], fs[i], n, n, i);
  }
  return samples;
}

// Motion samples of a sequence: frame-0 points and `frames` frames rotated about z.
void write_motion_samples(const std::string& path, const std::string& name, int64_t frames, int64_t n,
                          uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  std::vector<float> p0(3 * n), pts;
  for (auto& v : p0) v = float(u(rng));
  for (int64_t t = 0; t < frames; ++t) {
    const double a = 0.1 * t * (1 + seed % 3), c = std::cos(a), s = std::sin(a);
    for (int64_t i = 0; i < n; ++i)
      pts.insert(pts.end(), {float(c * p0[3 * i] - s * p0[3 * i + 1]), float(s * p0[3 * i] + c * p0[3 * i + 1]),
                             p0[3 * i + 2]});
  }
  h5::Writer w(path, test::provenance("", "dictionary_compress_test"), true);
  formats::MotionSamplesFile file;
  file.name = name;
  file.samples.surface = {std::vector<int32_t>(n, 0), std::vector<float>(3 * n, 1.0f / 3), std::vector<float>(n, 0.0f)};
  file.samples.frames = frames;
  file.samples.points = pts;
  formats::write_motion_samples(w, file);
  w.commit();
}

CompressJob job_for(const std::string& kind, const std::string& field, const std::vector<std::string>& samples,
                    const std::string& output) {
  CompressJob job;
  job.field = field;
  job.samples = samples;
  job.output = output;
  job.force = true;
  job.seed = 3;
  job.threads = 1;
  job.device = "cpu";
  const nlohmann::json s = cli::load_preset("tiny")[kind + "_dict"];
  job.settings = CompressSettings::from_json(s, kind, "tiny");
  job.config = s;
  return job;
}

std::vector<float> random_points(int64_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> p(3 * n);
  for (auto& v : p) v = u(rng);
  return p;
}

}  // namespace

TEST(SvdCompress, MeasurementsTakeEvenlySpacedRowsOfLargeSets) {
  // The demo's 19 shapes of 32,000 samples: every row.
  auto all = measured_rows(32000, 19);
  ASSERT_EQ(all.size(), 32000u);
  EXPECT_EQ(all.front(), 0);
  EXPECT_EQ(all.back(), 31999);
  // Its 304 motion frames of 20,000 points: 4,096 rows each, in order, spread over the whole
  // range (the samples' order puts the uniform samples before the near-surface ones).
  auto some = measured_rows(20000, 304);
  ASSERT_EQ(some.size(), 4096u);
  EXPECT_EQ(some.front(), 0);
  EXPECT_GE(some.back(), 20000 - 20000 / 4096 - 1);
  EXPECT_LT(some.back(), 20000);
  for (size_t j = 1; j < some.size(); ++j) EXPECT_GT(some[j], some[j - 1]);
  // Fewer instances, a larger share: about 2^20 rows in all.
  EXPECT_EQ(measured_rows(1000000, 2).size(), size_t(1) << 19);
  EXPECT_EQ(measured_rows(10, 1000000).size(), 10u);
  EXPECT_TRUE(measured_rows(0, 5).empty());
}

TEST(SvdCompress, FullRankZeroEpochsReproducesTheShapeField) {
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 21);
  write_small_field(f, dir.file("field.h5"));
  std::vector<std::string> samples;
  const Sdf fs[3] = {sphere, box, torus};
  // In a different order than the field: instances follow the command line, codes the names.
  for (int i : {2, 0, 1}) {
    samples.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(samples.back(), f.names[i], fs[i], 200, 200, i);
  }
  CompressJob job = job_for("shape", dir.file("field.h5"), samples, dir.file("dict.h5"));
  job.settings.k = 1000;
  job.settings.epochs = 0;
  job.settings.residual_init_std = 0;
  const CompressReport rep = svd_compress(job);
  EXPECT_NEAR(rep.error_before, rep.error_field, 1e-6);
  EXPECT_NEAR(rep.error_after, rep.error_field, 1e-6);
  for (double e : rep.energy) EXPECT_NEAR(e, 1.0, 1e-9);

  Dictionary d(dir.file("dict.h5"));
  EXPECT_EQ(d.kind(), "shape");
  ASSERT_EQ(d.num_instances(), 3);
  EXPECT_EQ(d.names(), (std::vector<std::string>{"seq2", "seq0", "seq1"}));
  const int64_t n = 300;
  const auto pts = random_points(n, 9);
  for (int64_t j = 0; j < 3; ++j) {
    const int64_t row = std::stoi(d.names()[j].substr(3));
    const std::vector<float> feat = d.feature(j);
    ASSERT_EQ((int64_t)feat.size(), d.feature_dim());
    std::vector<double> code(f.codes.begin() + row * 6, f.codes.begin() + (row + 1) * 6);
    for (int c = 0; c < 6; ++c) EXPECT_EQ(feat[c], f.codes[row * 6 + c]);
    double worst = 0;
    for (EvalPath p : {EvalPath::kFactorised, EvalPath::kComposed}) {
      d.set_path(p);
      d.set_chunk(128);  // several chunks, and the composed weights reused across them
      const auto y = d.shape_sdf(feat, pts.data(), n);
      ASSERT_EQ((int64_t)y.size(), n);
      for (int64_t i = 0; i < n; ++i) {
        const double x[3] = {pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]};
        worst = std::max(worst, std::abs(y[i] - f.forward(code, x)[0]));
      }
    }
    EXPECT_LT(worst, 1e-5) << "instance " << j;
  }
  EXPECT_EQ(d.points_evaluated(), 3 * 2 * n);
  // The layout recorded in the file is the network's.
  const h5::Reader r(dir.file("dict.h5"));
  EXPECT_EQ(r.format(), "dnf.shape-dict");
  EXPECT_EQ(r.shape("features"), (h5::Shape{3, d.feature_dim()}));
  EXPECT_EQ(r.shape("dictionary/layer3/U"), (h5::Shape{32 - 21, 11}));
  EXPECT_EQ(r.shape("dictionary/layer0/Ru"), (h5::Shape{32, job.settings.r}));
}

TEST(SvdCompress, FullRankZeroEpochsReproducesTheMotionField) {
  test::TempDir dir;
  const int64_t F = 3;
  const auto f = test::make_small_field("motion", 2, F, 31);
  write_small_field(f, dir.file("field.h5"));
  std::vector<std::string> samples;
  for (int i = 0; i < 2; ++i) {
    samples.push_back(dir.file("m" + std::to_string(i) + ".h5"));
    write_motion_samples(samples.back(), f.names[i], F, 150, i);
  }
  CompressJob job = job_for("motion", dir.file("field.h5"), samples, dir.file("dict.h5"));
  job.settings.k = 1000;
  job.settings.epochs = 0;
  job.settings.residual_init_std = 0;
  const CompressReport rep = svd_compress(job);
  EXPECT_EQ(rep.instances, 2 * F);
  EXPECT_NEAR(rep.error_before, rep.error_field, 1e-6);

  Dictionary d(dir.file("dict.h5"));
  EXPECT_EQ(d.kind(), "motion");
  EXPECT_EQ(d.num_frames(), F);
  const int64_t n = 200;
  const auto pts = random_points(n, 4);
  double worst = 0;
  for (int64_t i = 0; i < 2; ++i)
    for (int64_t t = 0; t < F; ++t) {
      const auto zs = d.shape_code(i);
      const auto feat = d.feature(i, t);
      std::vector<double> code(zs.begin(), zs.end());
      code.insert(code.end(), feat.begin(), feat.begin() + d.code_dim());
      const auto y = d.motion_positions(zs, feat, pts.data(), n);
      ASSERT_EQ((int64_t)y.size(), 3 * n);
      for (int64_t p = 0; p < n; ++p) {
        const double x[3] = {pts[3 * p], pts[3 * p + 1], pts[3 * p + 2]};
        const auto ref = f.forward(code, x);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(y[3 * p + c] - ref[c]));
      }
    }
  EXPECT_LT(worst, 1e-5);
  const h5::Reader r(dir.file("dict.h5"));
  EXPECT_EQ(r.shape("features"), (h5::Shape{2, F, d.feature_dim()}));
  EXPECT_EQ(r.shape("shape_codes"), (h5::Shape{2, 6}));
}

TEST(SvdCompress, LatentVariantIsTheCodeOnlyFieldWithFeaturesOfTheCodeAlone) {
  // The ablation baseline: features = the codes, decoded by the whole field (every SVD
  // component kept, shared by every instance): the code-only field within float rounding.
  test::TempDir dir;
  const auto f = test::make_small_field("motion", 2, 3, 31);
  write_small_field(f, dir.file("field.h5"));
  std::vector<std::string> samples;
  for (int i = 0; i < 2; ++i) {
    samples.push_back(dir.file("m" + std::to_string(i) + ".h5"));
    write_motion_samples(samples.back(), f.names[i], 3, 150, i);
  }
  CompressJob job = job_for("motion", dir.file("field.h5"), samples, dir.file("latent.h5"));
  job.variant = "latent";  // the preset's k, r and epochs do not apply
  const CompressReport rep = svd_compress(job);
  EXPECT_EQ(rep.epochs, 0);
  EXPECT_NEAR(rep.error_after, rep.error_field, 1e-6);
  Dictionary d(dir.file("latent.h5"));
  ASSERT_EQ(d.feature_dim(), d.code_dim());
  ASSERT_EQ(d.token_layout().size(), 1u);
  EXPECT_EQ(d.r(), 0);
  const int64_t n = 100;
  const auto pts = random_points(n, 5);
  double worst = 0;
  for (int64_t i = 0; i < 2; ++i)
    for (int64_t t = 0; t < 3; ++t) {
      const auto zs = d.shape_code(i);
      const auto feat = d.feature(i, t);
      std::vector<double> code(zs.begin(), zs.end());
      code.insert(code.end(), feat.begin(), feat.end());
      const auto y = d.motion_positions(zs, feat, pts.data(), n);
      for (int64_t p = 0; p < n; ++p) {
        const double x[3] = {pts[3 * p], pts[3 * p + 1], pts[3 * p + 2]};
        const auto ref = f.forward(code, x);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(y[3 * p + c] - ref[c]));
      }
    }
  EXPECT_LT(worst, 1e-5);
  const h5::Reader r(dir.file("latent.h5"));
  EXPECT_EQ(r.shape("features"), (h5::Shape{2, 3, d.code_dim()}));
  EXPECT_TRUE(r.has("dictionary/shared_coefficients"));
}

TEST(SvdCompress, SvdVariantTruncatesWithoutFineTuning) {
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 21);
  write_small_field(f, dir.file("field.h5"));
  const std::vector<std::string> samples = write_three_shapes(dir, f, 200);
  CompressJob job = job_for("shape", dir.file("field.h5"), samples, dir.file("svd.h5"));
  job.settings.k = 4;
  job.variant = "svd";
  const CompressReport rep = svd_compress(job);
  EXPECT_EQ(rep.epochs, 0);
  EXPECT_DOUBLE_EQ(rep.error_after, rep.error_before);
  // 4 of up to 32 components: another function than the (random, unfitted) field (the unclamped
  // error: this field saturates the 0.1 clamp almost everywhere, so the clamped one barely moves).
  EXPECT_GT(std::abs(rep.quality["sdf_l1"]["before"].get<double>() - rep.quality["sdf_l1"]["field"].get<double>()), 1e-3);
  ASSERT_EQ(rep.energy.size(), 9u);
  for (size_t l = 0; l + 1 < rep.energy.size(); ++l) EXPECT_LT(rep.energy[l], 0.9) << l;
  EXPECT_DOUBLE_EQ(rep.energy.back(), 1.0);  // the output layer has rank 1
  Dictionary d(dir.file("svd.h5"));
  EXPECT_EQ(d.feature_dim(), 6);
  EXPECT_EQ(d.k(), 4);
  EXPECT_EQ(d.r(), 0);
  const h5::Reader r(dir.file("svd.h5"));
  EXPECT_EQ(r.version(), "1.1");  // readers of 1.0 files still read 1.0 dictionaries
}

namespace {
// sum_l ||U_l^T R^u_l||^2 + ||V_l R^v_l^T||^2 of a written dictionary (what svd_reg penalises).
double stored_overlap(const std::string& path) {
  const auto file = formats::read_dictionary_file(path);
  double total = 0;
  for (const auto& L : file.layers) {
    const int64_t out = L.U.shape[0], k = L.U.shape[1], in = L.Vt.shape[1], r = L.Ru.shape[1];
    for (int64_t a = 0; a < k; ++a)
      for (int64_t b = 0; b < r; ++b) {
        double u = 0, v = 0;
        for (int64_t o = 0; o < out; ++o) u += double(L.U.data[o * k + a]) * L.Ru.data[o * r + b];
        for (int64_t i = 0; i < in; ++i) v += double(L.Vt.data[a * in + i]) * L.Rv.data[b * in + i];
        total += u * u + v * v;
      }
  }
  return total;
}
}  // namespace

TEST(SvdCompress, OrthogonalityPenaltyKeepsTheResidualOutOfTheKeptSubspace) {
  // svd_reg > 0 adds svd_reg * residual_overlap to every step: the fine-tuned residual must end
  // with a clearly smaller component in span(U) / span(V) than without the penalty.
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 41);
  write_small_field(f, dir.file("field.h5"));
  const std::vector<std::string> samples = write_three_shapes(dir, f, 200);
  double overlap[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    const std::string out = dir.file("d" + std::to_string(pass) + ".h5");
    CompressJob job = job_for("shape", dir.file("field.h5"), samples, out);
    job.settings.k = 4;
    job.settings.r = 4;
    job.settings.epochs = 30;
    job.settings.lr = 1e-2;
    job.settings.residual_init_std = 0.05;  // start well inside the kept subspace
    job.settings.svd_reg = pass == 0 ? 0.0 : 10.0;
    svd_compress(job);
    overlap[pass] = stored_overlap(out);
  }
  std::printf("residual overlap: svd_reg 0 %.4g, svd_reg 10 %.4g\n", overlap[0], overlap[1]);
  EXPECT_GT(overlap[0], 0);
  EXPECT_LT(overlap[1], 0.2 * overlap[0]);
}

TEST(SvdCompress, Bfloat16FineTuningFollowsTheFloat32LossCurve) {
  // precision bf16 against fp32, same seed and data: the per-epoch loss curves agree within 8%
  // over every 5-epoch window, and so do the reconstruction errors after fine-tuning (measured
  // in float32 for both). This random small field is harsher than trained ones: measured 5.6%
  // and 5.5% here, while the demo's motion dictionary ends at 0.00282 against fp32's 0.00281.
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 43);
  write_small_field(f, dir.file("field.h5"));
  const std::vector<std::string> samples = write_three_shapes(dir, f, 300);
  std::vector<float> curve[2];
  double after[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    const std::string out = dir.file("d" + std::to_string(pass) + ".h5");
    CompressJob job = job_for("shape", dir.file("field.h5"), samples, out);
    job.settings.k = 4;
    job.settings.r = 4;
    job.settings.epochs = 40;
    job.settings.lr = 1e-2;
    job.settings.precision = pass == 0 ? "fp32" : "bf16";
    after[pass] = svd_compress(job).error_after;
    curve[pass] = formats::read_dictionary_file(out).loss;
  }
  ASSERT_EQ(curve[0].size(), 40u);
  ASSERT_EQ(curve[1].size(), 40u);
  const double worst = test::worst_window_difference(curve[0], curve[1], 5);
  std::printf("loss fp32 %.5f -> %.5f, bf16 %.5f -> %.5f, worst 5-epoch difference %.2f%%; error after %.5f / %.5f\n",
              curve[0].front(), curve[0].back(), curve[1].front(), curve[1].back(), 100 * worst, after[0], after[1]);
  EXPECT_LT(curve[0].back(), 0.9 * curve[0].front());  // the fine-tuning does learn
  EXPECT_LT(worst, 0.08);
  EXPECT_GT(worst, 0.0);  // the bf16 path did run
  EXPECT_NEAR(after[1], after[0], 0.08 * after[0]);
}

TEST(SvdCompress, NewInstancesAgainstATrainedDictionaryKeepItsSharedPartsFrozen) {
  // make animate: a trained dictionary's U, V^T, bias and residual stay as they are; only the new
  // instance's coefficients are fine-tuned, from the dictionary's mean, and its error drops.
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 51);
  write_small_field(f, dir.file("field.h5"));
  const std::vector<std::string> samples = write_three_shapes(dir, f, 200);
  CompressJob job = job_for("shape", dir.file("field.h5"), samples, dir.file("base.h5"));
  job.settings.k = 4;
  job.settings.r = 4;
  job.settings.epochs = 10;
  svd_compress(job);
  CompressJob add = job_for("shape", dir.file("field.h5"), {samples[2]}, dir.file("new.h5"));
  add.dictionary = dir.file("base.h5");
  add.settings.epochs = 20;
  add.settings.lr = 1e-2;
  const CompressReport rep = svd_compress(add);
  EXPECT_EQ(rep.instances, 1);
  EXPECT_LT(rep.error_after, rep.error_before);
  const auto base = formats::read_dictionary_file(dir.file("base.h5"));
  const auto out = formats::read_dictionary_file(dir.file("new.h5"));
  EXPECT_EQ(out.k, base.k);
  EXPECT_EQ(out.r, base.r);
  ASSERT_EQ(out.layers.size(), base.layers.size());
  for (size_t l = 0; l < base.layers.size(); ++l) {
    EXPECT_EQ(out.layers[l].U.data, base.layers[l].U.data) << l;
    EXPECT_EQ(out.layers[l].Ru.data, base.layers[l].Ru.data) << l;
    EXPECT_EQ(out.layers[l].Rv.data, base.layers[l].Rv.data) << l;
  }
  EXPECT_EQ(out.names, std::vector<std::string>{f.names[2]});
  EXPECT_EQ(out.layout.size(), base.layout.size());
  // Another network than the dictionary's is refused, naming the dictionary.
  const auto other = test::make_small_field("shape", 3, 1, 52, /*width=*/24);  // same names
  write_small_field(other, dir.file("other.h5"));
  add.field = dir.file("other.h5");
  EXPECT_THROW(svd_compress(add), InputError);
}

TEST(SvdCompress, FineTunedCoefficientsBeatTheCodeOnlyField) {
  // A shape field fitted to four analytic shapes (tiny preset, 150 epochs), then compressed
  // with the tiny preset's k and r and fine-tuned: the per-instance error must drop clearly.
  test::TempDir dir;
  std::vector<std::string> samples;
  const Sdf fs[4] = {sphere, box, torus, capsule};
  for (int i = 0; i < 4; ++i) {
    samples.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(samples.back(), "shape" + std::to_string(i), fs[i], 800, 1600, 10 + i);
  }
  nn::FitJob fit;
  fit.inputs = samples;
  fit.output = dir.file("field.h5");
  fit.force = true;
  fit.seed = 2;
  fit.threads = 1;
  fit.device = "cpu";
  const nlohmann::json fs_preset = cli::load_preset("tiny")["shape_field"];
  fit.settings = nn::FitSettings::from_json(fs_preset, "tiny");
  fit.settings.epochs = 150;
  fit.config = fs_preset;
  nn::fit_shape(fit);

  CompressJob job = job_for("shape", fit.output, samples, dir.file("dict.h5"));
  // The preset's k and r (tiny: 48 and 32 of width 64, the paper's proportions), more steps.
  job.settings.epochs = 100;
  job.settings.batch_instances = 1;
  job.settings.lr = 5e-3;
  job.settings.lr_interval = 25;
  const CompressReport rep = svd_compress(job);
  std::printf("clamped sdf_l1 on the samples: code-only field %.5f, dictionary before fine-tuning %.5f, after %.5f\n",
              rep.error_field, rep.error_before, rep.error_after);
  std::printf("%s\n", rep.quality.dump().c_str());
  RecordProperty("sdf_l1_field", std::to_string(rep.error_field));
  RecordProperty("sdf_l1_after", std::to_string(rep.error_after));
  // Measured (tiny, k 48, r 32): clamped L1 0.0052 (field) -> 0.0032; near surface 0.0060 -> 0.0036.
  EXPECT_LT(rep.error_after, 0.8 * rep.error_field);
  EXPECT_LT(rep.quality["sdf_l1_near_surface"]["after"].get<double>(),
            0.8 * rep.quality["sdf_l1_near_surface"]["field"].get<double>());
  EXPECT_LT(rep.error_after, rep.error_before);
  // Stored in the file as well.
  const h5::Reader r(job.output);
  const auto after = r.read_f32("quality/after", {4});
  const auto field = r.read_f32("quality/field", {4});
  double sa = 0, sf = 0;
  for (int i = 0; i < 4; ++i) sa += after.data[i], sf += field.data[i];
  EXPECT_NEAR(sa / 4, rep.error_after, 1e-5);
  EXPECT_NEAR(sf / 4, rep.error_field, 1e-5);
  EXPECT_EQ(r.read_f32("loss").size(), 100);
}

TEST(SvdCompress, RejectsSamplesThatDoNotMatchTheField) {
  test::TempDir dir;
  const auto f = test::make_small_field("motion", 2, 3, 41);
  write_small_field(f, dir.file("field.h5"));
  write_motion_samples(dir.file("other.h5"), "not-in-field", 3, 50, 1);
  write_motion_samples(dir.file("frames.h5"), f.names[0], 2, 50, 1);
  write_motion_samples(dir.file("ok.h5"), f.names[1], 3, 50, 1);
  write_sdf_samples(dir.file("sdf.h5"), f.names[0], sphere, 50, 50, 1);
  auto run = [&](const std::vector<std::string>& s, const std::string& field) {
    svd_compress(job_for("motion", field, s, dir.file("out.h5")));
  };
  EXPECT_THROW(run({dir.file("other.h5")}, dir.file("field.h5")), InputError);
  EXPECT_THROW(run({dir.file("frames.h5")}, dir.file("field.h5")), InputError);
  EXPECT_THROW(run({dir.file("sdf.h5")}, dir.file("field.h5")), InputError);       // wrong samples kind
  EXPECT_THROW(run({dir.file("ok.h5"), dir.file("ok.h5")}, dir.file("field.h5")), InputError);  // twice
  EXPECT_THROW(run({dir.file("ok.h5")}, dir.file("ok.h5")), InputError);           // not a field
  EXPECT_FALSE(test::file_exists(dir.file("out.h5")));
  run({dir.file("ok.h5")}, dir.file("field.h5"));
  EXPECT_TRUE(test::file_exists(dir.file("out.h5")));
}

TEST(SvdCompress, InterruptedAndResumedEqualsUninterrupted) {
  test::TempDir dir;
  const auto f = test::make_small_field("shape", 3, 1, 51);
  write_small_field(f, dir.file("field.h5"));
  std::vector<std::string> samples;
  for (int i = 0; i < 3; ++i) {
    samples.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(samples.back(), f.names[i], sphere, 100, 100, i);
  }
  CompressJob job = job_for("shape", dir.file("field.h5"), samples, dir.file("full.h5"));
  job.settings.epochs = 4;
  job.settings.batch_instances = 2;  // 2 steps per epoch: the interrupt lands mid-epoch
  job.settings.points_per_instance = 100;
  job.settings.lr = 1e-2;
  job.settings.lr_interval = 2;
  svd_compress(job);

  CompressJob part = job;
  part.output = dir.file("resumed.h5");
  part.on_step = [](int64_t step) {
    if (step == 3) std::raise(SIGINT);
  };
  cli::reset_interrupted();
  EXPECT_THROW(svd_compress(part), Interrupted);
  cli::reset_interrupted();
  EXPECT_TRUE(test::file_exists(part.output + ".ckpt"));
  EXPECT_FALSE(test::file_exists(part.output));
  part.on_step = nullptr;
  part.checkpoint.resume = true;
  svd_compress(part);
  EXPECT_FALSE(test::file_exists(part.output + ".ckpt"));
  const h5::Reader a(job.output), b(part.output);
  for (const char* name : {"features", "dictionary/layer0/Ru", "dictionary/layer5/Rv", "loss"})
    EXPECT_EQ(a.read_f32(name).data, b.read_f32(name).data) << name;
}
