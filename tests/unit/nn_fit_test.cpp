// End-to-end tests of fit_shape / fit_motion on analytic data: SDF accuracy on four analytic
// shapes, motion accuracy on a rigid rotation and a bending cylinder, codes-only fitting, and
// interrupt + resume giving bit-identical weights.
#include <csignal>
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/formats/samples.hpp"
#include "common/io/error.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "common/nn/fit.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf;
using namespace dnf::nn;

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

struct Samples {
  std::vector<float> points, sdf;
};

// `uniform` points in [-1, 1]^3 and `near` points with |sdf| < band (by rejection).
Samples make_samples(const Sdf& f, int uniform, int near, double band, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Samples s;
  int nu = 0, nn = 0;
  while (nu < uniform || nn < near) {
    const double x = u(rng), y = u(rng), z = u(rng), d = f(x, y, z);
    const bool is_near = std::abs(d) < band;
    if (nu < uniform) ++nu;
    else if (is_near && nn < near) ++nn;
    else continue;
    s.points.insert(s.points.end(), {float(x), float(y), float(z)});
    s.sdf.push_back(float(d));
  }
  return s;
}

void write_sdf_samples(const std::string& path, const std::string& name, const Samples& s) {
  formats::SdfSamplesFile f;
  f.name = name;
  f.samples.points = s.points;
  f.samples.sdf = s.sdf;
  for (float d : s.sdf) f.samples.kind.push_back(std::abs(d) <= 0.02f ? formats::kNearSample : formats::kUniformSample);
  h5::Writer w(path, test::provenance("", "nn_fit_test"), true);
  formats::write_sdf_samples(w, f);
  w.commit();
}

FitJob job_for(const std::string& section, const std::vector<std::string>& inputs, const std::string& output) {
  FitJob job;
  job.inputs = inputs;
  job.output = output;
  job.force = true;
  job.seed = 5;
  job.threads = 1;
  job.device = "cpu";
  nlohmann::json s = cli::load_preset("tiny")[section];
  job.settings = FitSettings::from_json(s, "tiny");
  job.config = s;
  return job;
}

// Mean |f(x) - sdf| of a fitted shape field on samples.
double sdf_error(Field& f, int64_t row, const Samples& s) {
  const int64_t n = static_cast<int64_t>(s.sdf.size());
  torch::NoGradGuard ng;
  torch::Tensor x = torch::from_blob(const_cast<float*>(s.points.data()), {1, n, 3}, torch::kFloat32);
  torch::Tensor z = f.codes[row].reshape({1, 1, -1});
  torch::Tensor pred = f.net->forward(z, positional_encoding(x, f.config.frequencies)).reshape({n});
  torch::Tensor truth = torch::from_blob(const_cast<float*>(s.sdf.data()), {n}, torch::kFloat32);
  return (pred - truth).abs().mean().item<double>();
}

// Fraction of samples with |sdf| > margin whose predicted sign is right, on the worse of the two
// sides (inside, outside), so a constant field cannot score well.
double sign_agreement(Field& f, int64_t row, const Samples& s, double margin) {
  const int64_t n = static_cast<int64_t>(s.sdf.size());
  torch::NoGradGuard ng;
  torch::Tensor x = torch::from_blob(const_cast<float*>(s.points.data()), {1, n, 3}, torch::kFloat32);
  torch::Tensor z = f.codes[row].reshape({1, 1, -1});
  torch::Tensor pred = f.net->forward(z, positional_encoding(x, f.config.frequencies)).reshape({n});
  int64_t counted[2] = {0, 0}, right[2] = {0, 0};
  for (int64_t i = 0; i < n; ++i) {
    if (std::abs(s.sdf[i]) <= margin) continue;
    const int side = s.sdf[i] < 0;
    ++counted[side];
    right[side] += (pred[i].item<float>() < 0) == (s.sdf[i] < 0);
  }
  if (!counted[0] || !counted[1]) return 0.0;
  return std::min(double(right[0]) / counted[0], double(right[1]) / counted[1]);
}

// Motion: frame t of a point p (frame-0 position).
using Motion = std::function<std::array<double, 3>(const std::array<double, 3>&, int t)>;

std::array<double, 3> rotate(const std::array<double, 3>& p, int t) {
  const double a = 0.12 * t, c = std::cos(a), s = std::sin(a);  // about z, up to ~48 degrees
  return {c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]};
}
std::array<double, 3> bend(const std::array<double, 3>& p, int t) {
  // A cylinder along z bent in the x-z plane: curvature grows with t (arc of length z).
  const double k = 0.15 * t;
  if (k < 1e-9) return p;
  const double r = 1.0 / k, th = p[2] * k;
  return {r - (r - p[0]) * std::cos(th), p[1], (r - p[0]) * std::sin(th)};
}

// Points on a box surface (rotation) or cylinder surface (bending), with normal offsets.
std::vector<std::array<double, 3>> surface_points(bool cylinder, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> off(0, 0.002);
  std::vector<std::array<double, 3>> v;
  while (static_cast<int>(v.size()) < n) {
    if (cylinder) {
      const double a = M_PI * u(rng), z = 0.8 * u(rng), r = 0.2 + off(rng);
      v.push_back({r * std::cos(a), r * std::sin(a), z});
    } else {
      std::array<double, 3> p = {0.6 * u(rng), 0.4 * u(rng), 0.3 * u(rng)};
      const int axis = static_cast<int>(rng() % 3);
      const double half[3] = {0.6, 0.4, 0.3};
      p[axis] = (rng() % 2 ? 1 : -1) * (half[axis] + off(rng));
      v.push_back(p);
    }
  }
  return v;
}

void write_motion_samples(const std::string& path, const std::string& name, const Motion& m,
                          const std::vector<std::array<double, 3>>& p0, int frames) {
  const int64_t n = static_cast<int64_t>(p0.size());
  std::vector<float> pts;
  for (int t = 0; t < frames; ++t)
    for (const auto& p : p0) {
      const auto q = m(p, t);
      pts.insert(pts.end(), {float(q[0]), float(q[1]), float(q[2])});
    }
  // Only the positions matter to the fit; the surface description is a placeholder triangle.
  formats::MotionSamplesFile f;
  f.name = name;
  f.samples.surface.tri_ids.assign(n, 0);
  for (int64_t i = 0; i < n; ++i) f.samples.surface.bary.insert(f.samples.surface.bary.end(), {1.0f, 0.0f, 0.0f});
  f.samples.surface.offsets.assign(n, 0.0f);
  f.samples.frames = frames;
  f.samples.points = pts;
  h5::Writer w(path, test::provenance("", "nn_fit_test"), true);
  formats::write_motion_samples(w, f);
  w.commit();
}

// A shape field file with given names and random codes (the motion fit only reads the codes).
void write_shape_field(const std::string& path, const std::vector<std::string>& names, int64_t code_dim) {
  torch::manual_seed(0);
  Field f;
  f.config.kind = "shape";
  f.config.code_dims = {code_dim};
  f.config.frequencies = 2;
  f.config.width = 32;
  f.net = FieldMLP(f.config);
  f.codes = torch::randn({static_cast<int64_t>(names.size()), code_dim}) * 0.05;
  f.names = names;
  h5::Writer w(path, test::provenance("dnf.shape-field", "nn_fit_test"), true);
  write_field(w, f);
  w.commit();
}

std::vector<std::vector<float>> read_all_params(const std::string& path) {
  h5::Reader r(path);
  std::vector<std::vector<float>> out;
  for (const auto& d : r.datasets())
    if (d.rfind("network/", 0) == 0 || d == "codes") out.push_back(r.read_f32(d).data);
  return out;
}

}  // namespace

class FitShapePrecision : public ::testing::TestWithParam<std::string> {};

// The tiny preset as is ("auto": bf16 where the CPU has it), and forced to float32.
TEST_P(FitShapePrecision, TinyPresetFitsFourAnalyticShapes) {
  test::TempDir dir;
  const std::vector<std::pair<std::string, Sdf>> shapes = {
      {"sphere", sphere}, {"torus", torus}, {"box", box}, {"capsule", capsule}};
  std::vector<std::string> inputs;
  const nlohmann::json bake = cli::load_preset("tiny")["sdf_bake"];
  for (size_t i = 0; i < shapes.size(); ++i) {
    inputs.push_back(dir.file(shapes[i].first + ".h5"));
    write_sdf_samples(inputs.back(), shapes[i].first,
                      make_samples(shapes[i].second, bake["uniform"], bake["near"], 0.02, 100 + i));
  }
  FitJob job = job_for("shape_field", inputs, dir.file("shape.h5"));
  if (GetParam() != "preset") job.settings.precision = GetParam();
  // Three times the tiny preset's schedule: long enough to fit four shapes well (the preset is
  // sized for a pipeline that only has to run).
  job.settings.epochs *= 3;
  job.settings.lr_interval *= 3;
  const FitReport rep = fit_shape(job);
  Field f = read_field(job.output, "shape");
  ASSERT_EQ(f.names.size(), 4u);
  EXPECT_EQ(static_cast<int64_t>(f.loss.size()), job.settings.epochs);
  EXPECT_LT(f.loss.back(), f.loss.front());
  for (size_t i = 0; i < shapes.size(); ++i) {
    ASSERT_EQ(f.names[i], shapes[i].first);
    // Held-back points within 0.02 of the surface, like the training's near samples. A field
    // that outputs zero everywhere scores their mean |sdf| (about 0.01) and gets every inside
    // point's sign wrong, so the error must be well below that and the signs right on both sides.
    const Samples held = make_samples(shapes[i].second, 0, 2000, 0.02, 900 + i);
    const double err = sdf_error(f, i, held);
    double zero_field = 0;
    for (float d : held.sdf) zero_field += std::abs(d) / held.sdf.size();
    const double signs = sign_agreement(f, i, held, 0.005);
    std::printf("%s: mean |SDF error| near the surface %.5f (zero field %.5f), right signs %.1f%% (worse side)\n",
                shapes[i].first.c_str(), err, zero_field, 100 * signs);
    EXPECT_LT(err, 0.004) << shapes[i].first;
    EXPECT_LT(err, 0.4 * zero_field) << shapes[i].first;
    EXPECT_GT(signs, 0.95) << shapes[i].first;
  }
  std::printf("fit-shape tiny (%s): %.2fs, %.3g points/s\n", GetParam().c_str(), rep.seconds, rep.points_per_second);
}
INSTANTIATE_TEST_SUITE_P(Precisions, FitShapePrecision, ::testing::Values("preset", "fp32"));

TEST(FitMotion, RigidRotationAndBendingCylinder) {
  test::TempDir dir;
  const int frames = cli::load_preset("tiny")["frames"];
  const int n = cli::load_preset("tiny")["mesh_sample"]["points"];
  write_motion_samples(dir.file("rot.h5"), "rot", rotate, surface_points(false, n, 1), frames);
  write_motion_samples(dir.file("bend.h5"), "bend", bend, surface_points(true, n, 2), frames);
  FitJob job = job_for("motion_field", {dir.file("rot.h5"), dir.file("bend.h5")}, dir.file("motion.h5"));
  const nlohmann::json shape = cli::load_preset("tiny")["shape_field"];
  write_shape_field(dir.file("shape.h5"), {"bend", "rot", "unused"}, shape["code_dim"]);
  job.shape_field = dir.file("shape.h5");
  const FitReport rep = fit_motion(job);
  Field f = read_field(job.output, "motion");
  ASSERT_EQ(f.codes.sizes(), (std::vector<int64_t>{2, frames, job.settings.code_dim}));
  Field shape_field = read_field(dir.file("shape.h5"), "shape");
  EXPECT_TRUE(torch::equal(f.shape_codes[0], shape_field.codes[1]));  // "rot" matched by name
  const std::vector<std::pair<Motion, bool>> motions = {{rotate, false}, {bend, true}};
  torch::NoGradGuard ng;
  for (int s = 0; s < 2; ++s) {
    const auto held = surface_points(motions[s].second, 1000, 50 + s);
    const double size = motions[s].second ? 1.6 : 1.2;  // longest side of frame 0
    torch::Tensor x0 = torch::empty({1, 1000, 3});
    for (int i = 0; i < 1000; ++i)
      for (int k = 0; k < 3; ++k) x0[0][i][k] = held[i][k];
    torch::Tensor code = torch::cat({f.shape_codes[s].unsqueeze(0).expand({frames, -1}), f.codes[s]}, 1).unsqueeze(0);
    torch::Tensor pred = x0.unsqueeze(1) + f.net->forward(code, positional_encoding(x0, f.config.frequencies));
    double worst = 0;
    for (int t = 0; t < frames; ++t) {
      double err = 0;
      for (int i = 0; i < 1000; ++i) {
        const auto q = motions[s].first(held[i], t);
        double d2 = 0;
        for (int k = 0; k < 3; ++k) d2 += std::pow(pred[0][t][i][k].item<double>() - q[k], 2);
        err += std::sqrt(d2);
      }
      worst = std::max(worst, err / 1000 / size);
    }
    std::printf("%s: worst per-frame mean position error %.3f%% of the size\n", s ? "bend" : "rot", 100 * worst);
    EXPECT_LT(worst, 0.01);
  }
  std::printf("fit-motion tiny: %.2fs, %.3g point-frames/s\n", rep.seconds, rep.points_per_second);
}

TEST(FitShape, MicroBatchedStepsEqualWholeSteps) {
  test::TempDir dir;
  std::vector<std::string> inputs;
  const Sdf fs[3] = {sphere, torus, box};
  for (int i = 0; i < 3; ++i) {
    inputs.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(inputs.back(), "s" + std::to_string(i), make_samples(fs[i], 300, 300, 0.02, i));
  }
  FitJob job = job_for("shape_field", inputs, dir.file("whole.h5"));
  job.settings.epochs = 3;
  job.settings.precision = "fp32";
  fit_shape(job);
  FitJob parts = job;
  parts.output = dir.file("parts.h5");
  parts.scale.chunk_rows = 77;  // sequences split into point ranges
  fit_shape(parts);
  const auto a = read_all_params(job.output), b = read_all_params(parts.output);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    double diff = 0, norm = 0;
    for (size_t j = 0; j < a[i].size(); ++j) diff += std::pow(a[i][j] - b[i][j], 2), norm += std::pow(a[i][j], 2);
    EXPECT_LT(std::sqrt(diff / norm), 1e-5) << "dataset " << i;
  }
}

TEST(FitShape, InterruptedAndResumedEqualsUninterrupted) {
  test::TempDir dir;
  std::vector<std::string> inputs;
  const Sdf fs[3] = {sphere, torus, box};
  for (int i = 0; i < 3; ++i) {
    inputs.push_back(dir.file("s" + std::to_string(i) + ".h5"));
    write_sdf_samples(inputs.back(), "s" + std::to_string(i), make_samples(fs[i], 300, 300, 0.02, i));
  }
  FitJob job = job_for("shape_field", inputs, dir.file("full.h5"));
  job.settings.epochs = 6;
  job.settings.batch_sequences = 2;  // 2 steps per epoch: the interrupt lands mid-epoch
  job.settings.points_per_sequence = 200;
  job.settings.lr_interval = 3;
  job.settings.code_reg_ramp = 4;
  fit_shape(job);

  FitJob part = job;
  part.output = dir.file("resumed.h5");
  part.on_step = [](int64_t step) {
    if (step == 5) std::raise(SIGINT);
  };
  cli::reset_interrupted();
  EXPECT_THROW(fit_shape(part), Interrupted);
  cli::reset_interrupted();
  EXPECT_TRUE(test::file_exists(part.output + ".ckpt"));
  EXPECT_FALSE(test::file_exists(part.output));
  part.on_step = nullptr;
  part.checkpoint.resume = true;
  fit_shape(part);
  EXPECT_FALSE(test::file_exists(part.output + ".ckpt"));  // removed after success

  const auto a = read_all_params(job.output), b = read_all_params(part.output);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << "dataset " << i;
  EXPECT_EQ(h5::Reader(job.output).read_f32("loss").data, h5::Reader(part.output).read_f32("loss").data);
}

TEST(FitShape, CodesOnlyFitsNewShapesWithTheNetworkFrozen) {
  test::TempDir dir;
  std::vector<std::string> train;
  const Sdf fs[2] = {sphere, capsule};
  for (int i = 0; i < 2; ++i) {
    train.push_back(dir.file("t" + std::to_string(i) + ".h5"));
    write_sdf_samples(train.back(), "t" + std::to_string(i), make_samples(fs[i], 300, 600, 0.02, i));
  }
  FitJob job = job_for("shape_field", train, dir.file("field.h5"));
  fit_shape(job);
  write_sdf_samples(dir.file("new.h5"), "new", make_samples(sphere, 300, 600, 0.02, 77));
  FitJob codes = job_for("shape_field", {dir.file("new.h5")}, dir.file("new-field.h5"));
  codes.codes_only = true;
  codes.field = job.output;
  fit_shape(codes);
  Field a = read_field(job.output, "shape"), b = read_field(codes.output, "shape");
  auto pa = a.net->named_parameters(), pb = b.net->named_parameters();
  for (const auto& p : pa) EXPECT_TRUE(torch::equal(p.value(), pb[p.key()])) << p.key();
  EXPECT_EQ(b.names, std::vector<std::string>{"new"});
  // The new code reproduces a sphere about as well as the training code does.
  const Samples held = make_samples(sphere, 0, 1000, 0.02, 901);
  EXPECT_LT(sdf_error(b, 0, held), 2 * sdf_error(a, 0, held) + 0.005);
}

TEST(FitMotion, MismatchedShapeCodesAreInputErrors) {
  test::TempDir dir;
  write_motion_samples(dir.file("rot.h5"), "rot", rotate, surface_points(false, 200, 1), 4);
  write_shape_field(dir.file("shape.h5"), {"other"}, 16);
  FitJob job = job_for("motion_field", {dir.file("rot.h5")}, dir.file("motion.h5"));
  job.shape_field = dir.file("shape.h5");
  try {
    fit_motion(job);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'rot'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(test::file_exists(job.output));
}
