// train-shape / train-motion / sample as library calls: tiny models overfit 3 training
// features and generate samples close to them; 18-frame samples from windows of 6 are
// continuous; an interrupted and resumed training equals an uninterrupted one.
#include <gtest/gtest.h>

#include <csignal>
#include <cmath>

#include "common/cli/program.hpp"
#include "common/diffusion/features.hpp"
#include "common/diffusion/train.hpp"
#include "common/io/error.hpp"
#include "common/io/h5.hpp"
#include "test_util.hpp"

using namespace dnf;
using namespace dnf::diffusion;

namespace {
const char* kShapeLayout = R"([{"name":"code","length":6},{"name":"layer0","length":5},{"name":"layer1","length":3}])";
const char* kMotionLayout = R"([{"name":"code","length":4},{"name":"layer0","length":3}])";
constexpr int64_t I = 3, F = 12, Ds = 14, Dm = 7;

// Motion i at (fractional) frame f: base_i + sin(0.35 f + phase_i), per dimension.
torch::Tensor g_phase, g_base;  // (I, 1, Dm)
torch::Tensor motion_at(int64_t i, const torch::Tensor& frames) {
  return g_base[i] + torch::sin(0.35 * frames.view({-1, 1}) + g_phase[i]);  // (n, Dm)
}

// Shape i: a random vector of norm ~ 2 sqrt(14). Motion i: per-dimension sinusoids, smooth.
void write_features(const std::string& shape, const std::string& motion) {
  torch::manual_seed(11);
  auto s = torch::randn({I, Ds}) * 2;
  g_phase = torch::rand({I, 1, Dm}) * 6.28;
  g_base = torch::randn({I, 1, Dm});
  std::vector<torch::Tensor> ms;
  for (int64_t i = 0; i < I; ++i) ms.push_back(motion_at(i, torch::arange(F, torch::kFloat)));
  auto m = torch::stack(ms).contiguous();
  std::vector<std::string> names{"a", "b", "c"};
  h5::Provenance p;
  p.format = "dnf.shape-dict";
  h5::Writer ws(shape, p, true);
  ws.write("features", s.data_ptr<float>(), {I, Ds});
  ws.write_strings("names", names);
  ws.set_attr("", "token_layout", kShapeLayout);
  ws.commit();
  p.format = "dnf.motion-dict";
  h5::Writer wm(motion, p, true);
  wm.write("features", m.data_ptr<float>(), {I, F, Dm});
  wm.write_strings("names", names);
  wm.set_attr("", "token_layout", kMotionLayout);
  wm.commit();
}

TrainJob tiny_job(const std::string& in, const std::string& out, bool motion) {
  TrainJob j;
  j.input = in;
  j.output = out;
  j.force = true;
  j.quiet = true;
  j.threads = 1;
  j.device = "cpu";
  auto& s = j.settings;
  s.width = 32;
  s.blocks = 2;
  s.heads = 2;
  // 100 steps with beta_end 0.1 reach the paper schedule's final noise (abar_T ~ 0.006).
  s.timesteps = 100;
  s.beta_end = 0.1;
  s.lr = 2e-3;
  s.weight_decay = 0.0;
  s.lr_decay = 0.5;
  s.lr_decay_every = 1000;
  s.standardize = true;
  s.batch = 24;
  if (motion) {
    s.window = 6;
    s.condition = "tokens";
    s.reverse = true;
    s.jitter_max_step = 0;
  }
  return j;
}

torch::Tensor read(const std::string& path, const std::string& name) {
  auto a = h5::Reader(path).read_f32(name);
  return torch::from_blob(a.data.data(), a.shape, torch::kFloat).clone();
}

// Smallest distance from each row of a (N, D) to the rows of b (M, D).
torch::Tensor nearest(const torch::Tensor& a, const torch::Tensor& b) {
  return std::get<0>(torch::cdist(a, b).min(1));
}
}  // namespace

TEST(DiffusionTrain, TinyPriorsOverfitAndSampleCloseToTheTrainingFeatures) {
  test::TempDir dir;
  write_features(dir.file("shape.h5"), dir.file("motion.h5"));
  TrainJob sj = tiny_job(dir.file("shape.h5"), dir.file("shape-prior.h5"), false);
  sj.settings.epochs = 700;
  const auto sr = train_shape_prior(sj);
  TrainJob mj = tiny_job(dir.file("motion.h5"), dir.file("motion-prior.h5"), true);
  mj.shape_input = dir.file("shape.h5");
  mj.settings.epochs = 400;  // 42 windows: 2 steps per epoch
  mj.settings.lr_decay_every = 150;
  const auto mr = train_motion_prior(mj);
  std::printf("train: shape %.1fs (%.0f steps/s, loss %.4f), motion %.1fs (%.0f steps/s, loss %.4f)\n", sr.seconds,
              sr.steps_per_second, sr.final_loss, mr.seconds, mr.steps_per_second, mr.final_loss);
  EXPECT_EQ(h5::Reader(sj.output).read_f32("loss").data.size(), 700u);

  SampleJob job;
  job.shape_prior = sj.output;
  job.motion_prior = mj.output;
  job.output = dir.file("gen.h5");
  job.count = 12;
  job.frames = 18;
  job.steps = 25;
  job.context = 2;
  job.threads = 1;
  job.device = "cpu";
  job.quiet = true;
  sample(job);
  const auto train_s = read_shape_features(dir.file("shape.h5")).features;
  const auto gen_s = read(job.output, "shape_features");
  const auto gen_m = read(job.output, "motion_features");
  ASSERT_EQ(gen_s.sizes(), (std::vector<int64_t>{12, Ds}));
  ASSERT_EQ(gen_m.sizes(), (std::vector<int64_t>{12, 18, Dm}));
  // Shapes: each sample's nearest training feature is much closer than the training features are
  // to each other.
  auto d = torch::cdist(train_s, train_s);
  const double pair_min = (d + 1e9 * torch::eye(I)).min().item<double>();
  const double worst = nearest(gen_s, train_s).max().item<double>();
  std::printf("shape samples: worst nearest-training distance %.3f, closest training pair %.3f\n", worst, pair_min);
  EXPECT_LT(worst, 0.2 * pair_min);

  // Motion: animate the training shapes; the first window is close to a window of that
  // sequence, and frames stay continuous across out-painting passes (boundaries at 6, 10, 14).
  SampleJob given = job;
  given.shapes = dir.file("shape.h5");
  given.output = dir.file("given.h5");
  sample(given);
  const auto train_m = read_motion_features(dir.file("motion.h5")).features;  // (3, 12, 7)
  const auto gm = read(given.output, "motion_features");                   // (3, 18, 7)
  ASSERT_EQ(gm.sizes(), (std::vector<int64_t>{3, 18, Dm}));
  // Windows of each training motion at every start in [0, F - 6] in steps of 0.1 frames, both
  // directions: the curve the training windows sample (a model may land between them).
  auto family = [&](int64_t k) {
    std::vector<torch::Tensor> w;
    for (int64_t s10 = 0; s10 <= (F - 6) * 10; ++s10) {
      auto win = motion_at(k, torch::arange(6, torch::kFloat) + 0.1 * s10);
      w.push_back(win.reshape({1, -1}));
      w.push_back(win.flip({0}).reshape({1, -1}));
    }
    return torch::cat(w);
  };
  double across = 0, within = 0, max_across = 0, max_within = 0;
  for (int64_t i = 0; i < I; ++i) {
    std::vector<torch::Tensor> all;
    for (int64_t k = 0; k < I; ++k)
      if (k != i) all.push_back(family(k));
    auto own = family(i);
    auto first = gm[i].narrow(0, 0, 6).reshape({1, -1});
    const double to_own = nearest(first, own).item<double>();
    const double to_others = nearest(first, torch::cat(all)).item<double>();
    std::printf("motion %lld: first window to own sequence %.3f, to others %.3f\n", (long long)i, to_own, to_others);
    EXPECT_LT(to_own, to_others);
    auto steps = (gm[i].narrow(0, 1, 17) - gm[i].narrow(0, 0, 17)).norm(2, 1);  // (17): frame f+1 - f
    for (int64_t f = 1; f < 18; ++f) {
      const double v = steps[f - 1].item<double>();
      if (f == 6 || f == 10 || f == 14) across += v / 9, max_across = std::max(max_across, v);
      else within += v / 42, max_within = std::max(max_within, v);
    }
  }
  // The tiny model is far from exact (its windows wobble, and boundary steps come out about twice
  // the within-window ones), so this only rules out gross discontinuities, such as independent
  // windows would give (their boundary steps are the distance between unrelated windows, ~4x).
  // The exact continuity of the procedure is checked with a Bayes-optimal denoiser in
  // diffusion_schedule_test.
  std::printf("motion steps: across windows mean %.3f max %.3f, within mean %.3f max %.3f\n", across, max_across,
              within, max_within);
  EXPECT_LE(across, 2.5 * within);
  EXPECT_LE(max_across, 2.0 * max_within);
  // Same seed: same bytes.
  SampleJob again = given;
  again.output = dir.file("again.h5");
  sample(again);
  EXPECT_TRUE(torch::equal(read(again.output, "motion_features"), gm));
}

TEST(DiffusionTrain, InterruptedAndResumedEqualsUninterrupted) {
  test::TempDir dir;
  write_features(dir.file("shape.h5"), dir.file("motion.h5"));
  TrainJob job = tiny_job(dir.file("motion.h5"), dir.file("full.h5"), true);
  job.shape_input = dir.file("shape.h5");
  job.settings.width = 16;
  job.settings.blocks = 1;
  job.settings.epochs = 3;
  job.settings.jitter_max_step = 10;
  job.settings.lr_decay_every = 2;
  train_motion_prior(job);
  TrainJob part = job;
  part.output = dir.file("resumed.h5");
  part.on_step = [](int64_t step) {
    if (step == 3) std::raise(SIGINT);  // mid-epoch (2 steps per epoch)
  };
  cli::reset_interrupted();
  EXPECT_THROW(train_motion_prior(part), dnf::Interrupted);
  cli::reset_interrupted();
  EXPECT_TRUE(test::file_exists(part.output + ".ckpt"));
  EXPECT_FALSE(test::file_exists(part.output));
  part.on_step = nullptr;
  part.checkpoint.resume = true;
  train_motion_prior(part);
  EXPECT_FALSE(test::file_exists(part.output + ".ckpt"));
  h5::Reader a(job.output), b(part.output);
  for (const auto& name : a.datasets()) {
    if (a.dtype(name) != "float32") continue;
    EXPECT_EQ(a.read_f32(name).data, b.read_f32(name).data) << name;
  }
}

TEST(DiffusionTrain, BadInputsAreRejectedWithInputError) {
  test::TempDir dir;
  write_features(dir.file("shape.h5"), dir.file("motion.h5"));
  TrainJob j = tiny_job(dir.file("motion.h5"), dir.file("p.h5"), false);
  EXPECT_THROW(train_shape_prior(j), dnf::InputError);  // a motion-dict is not a shape-dict
  TrainJob m = tiny_job(dir.file("motion.h5"), dir.file("p.h5"), true);
  m.shape_input = dir.file("shape.h5");
  m.settings.window = 13;  // longer than the 12 frames
  EXPECT_THROW(train_motion_prior(m), dnf::InputError);
  EXPECT_FALSE(test::file_exists(dir.file("p.h5")));
}
