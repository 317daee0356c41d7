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
#include "tests/fixtures/feature_files.hpp"
#include "test_util.hpp"

using namespace dnf;
using namespace dnf::diffusion;

namespace {
constexpr int64_t I = 3, F = 16, Ds = test::kShapeFeatureDim, Dm = test::kMotionFeatureDim;

// Motion i at (fractional) frame f: base_i + sin(2 pi f / 8 + phase_i), per dimension: periodic,
// so every window of a 16-frame sequence has a continuation among the training windows.
torch::Tensor g_phase, g_base;  // (I, 1, Dm)
torch::Tensor motion_at(int64_t i, const torch::Tensor& frames) {
  return g_base[i] + torch::sin(2 * M_PI / 8 * frames.view({-1, 1}) + g_phase[i]);  // (n, Dm)
}

// Shape i: a random vector of norm ~ 2 sqrt(14). Motion i: per-dimension sinusoids, smooth and periodic.
void write_features(const std::string& shape, const std::string& motion) {
  torch::manual_seed(11);
  auto s = torch::randn({I, Ds}) * 2;
  g_phase = torch::rand({I, 1, Dm}) * 6.28;
  g_base = torch::randn({I, 1, Dm});
  std::vector<torch::Tensor> ms;
  for (int64_t i = 0; i < I; ++i) ms.push_back(motion_at(i, torch::arange(F, torch::kFloat)));
  auto m = torch::stack(ms).contiguous();
  const std::vector<std::string> names{"a", "b", "c"};
  test::write_feature_files(shape, motion, names, std::vector<float>(s.data_ptr<float>(), s.data_ptr<float>() + I * Ds), F,
                            std::vector<float>(m.data_ptr<float>(), m.data_ptr<float>() + I * F * Dm));
}

TrainJob tiny_job(const std::string& in, const std::string& out, bool motion) {
  TrainJob j;
  j.input = in;
  j.output = out;
  j.force = true;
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
    s.context_training = 0.5;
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
  // Wider and longer than the shape prior: continuing a context needs a better fit than
  // generating windows does.
  mj.settings.width = 64;
  mj.settings.epochs = 1200;  // 66 windows: 3 steps per epoch
  mj.settings.lr_decay_every = 400;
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
  EXPECT_EQ(h5::Reader(given.output).attr("", "context_mode"), "clean");  // auto: the prior was trained for it
  const auto gm = read(given.output, "motion_features");  // (3, 18, 7)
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
  for (int64_t i = 0; i < I; ++i) {
    std::vector<torch::Tensor> all;
    for (int64_t k = 0; k < I; ++k)
      if (k != i) all.push_back(family(k));
    auto first = gm[i].narrow(0, 0, 6).reshape({1, -1});
    const double to_own = nearest(first, family(i)).item<double>();
    const double to_others = nearest(first, torch::cat(all)).item<double>();
    std::printf("motion %lld: first window to own sequence %.3f, to others %.3f\n", (long long)i, to_own, to_others);
    EXPECT_LT(to_own, to_others);
  }
  // Frame-to-frame steps at the pass boundaries against those within windows, over three seeds.
  // Every training window continues periodically, so an exact model continues every context
  // without a jump. Context 2: boundaries at frames 6, 10, 14; context 0 (independent windows,
  // the control): 6, 12.
  struct Steps { double across = 0, within = 0, max_across = 0, max_within = 0; };
  auto steps_of = [&](const std::string& mode, int64_t context) {
    Steps r;
    int64_t na = 0, nw = 0;
    for (uint64_t seed : {1, 2, 3}) {
      SampleJob j = given;
      j.seed = seed;
      j.context = context;
      j.context_mode = mode;
      j.output = dir.file(mode + std::to_string(context) + "-" + std::to_string(seed) + ".h5");
      sample(j);
      const auto m = read(j.output, "motion_features");
      const auto d = (m.narrow(1, 1, 17) - m.narrow(1, 0, 17)).norm(2, 2);  // (3, 17): frame f+1 - f
      for (int64_t i = 0; i < I; ++i)
        for (int64_t f = 1; f < 18; ++f) {
          const double v = d[i][f - 1].item<double>();
          if (f >= 6 && (f - 6) % (6 - context) == 0) r.across += v, r.max_across = std::max(r.max_across, v), ++na;
          else r.within += v, r.max_within = std::max(r.max_within, v), ++nw;
        }
    }
    r.across /= double(na);
    r.within /= double(nw);
    std::printf("motion steps (%s context %lld): across windows mean %.3f max %.3f, within mean %.3f max %.3f\n",
                mode.c_str(), (long long)context, r.across, r.max_across, r.within, r.max_within);
    return r;
  };
  const Steps clean = steps_of("clean", 2), renoise = steps_of("renoise", 2), independent = steps_of("clean", 0);
  (void)renoise;  // SPEC's re-noised context on the same prior, printed for comparison
  // With the clean context (the prior was trained with clean-context windows) the boundary steps
  // are no larger than the steps within windows: on average (10% tolerance), at their largest
  // (15%), and far from what independent windows give. Over training seeds 1, 3 and 4 the mean
  // ratio was 0.96, 0.89, 0.97 and the ratio of the largest steps 0.98, 1.03, 0.86; SPEC's
  // re-noised context gave mean ratios of 1.48-1.57 and independent windows 1.73-1.87. The
  // exact continuity of the procedure is checked with an exact denoiser in diffusion_schedule_test.
  EXPECT_LE(clean.across, 1.1 * clean.within);
  EXPECT_LE(clean.max_across, 1.15 * clean.max_within);
  EXPECT_LE(clean.across / clean.within - 1, 0.25 * (independent.across / independent.within - 1));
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
  m.settings.window = F + 1;  // longer than the sequences
  EXPECT_THROW(train_motion_prior(m), dnf::InputError);
  EXPECT_FALSE(test::file_exists(dir.file("p.h5")));
}


TEST(DiffusionTrain, DecayAllDecaysTheLayerNormsToo) {
  // decay_all (the released run: AdamW over every parameter) shrinks the LayerNorm gains with the
  // weights; without it they are not decayed and stay near their initial 1.
  test::TempDir dir;
  write_features(dir.file("shape.h5"), dir.file("motion.h5"));
  double mean_gain[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    TrainJob j = tiny_job(dir.file("shape.h5"), dir.file("p" + std::to_string(pass) + ".h5"), false);
    j.settings.epochs = 20;  // 3 examples, batch 24: one step per epoch
    j.settings.lr = 1e-2;
    j.settings.weight_decay = 5;  // a factor 1 - 0.05 per step
    j.settings.decay_all = pass == 1;
    train_shape_prior(j);
    const h5::Reader r(j.output);
    double sum = 0;
    int64_t n = 0;
    for (const auto& name : r.datasets()) {
      if (name.find("norm") == std::string::npos || name.size() < 7 || name.substr(name.size() - 6) != "weight")
        continue;
      for (float v : r.read_f32(name).data) sum += v, ++n;
    }
    ASSERT_GT(n, 0) << "no LayerNorm weights found in the prior";
    mean_gain[pass] = sum / n;
  }
  std::printf("mean LayerNorm gain after 20 steps: decay_all false %.3f, true %.3f\n", mean_gain[0], mean_gain[1]);
  EXPECT_GT(mean_gain[0], 0.75);
  EXPECT_LT(mean_gain[1], 0.6);
}

TEST(DiffusionTrain, Bf16TrainingFollowsTheFp32LossCurve) {
  // precision bf16 (autocast: the linear layers and the attention products) against fp32, same
  // seed and data, for both priors: the loss curves agree within a few percent.
  test::TempDir dir;
  write_features(dir.file("shape.h5"), dir.file("motion.h5"));
  for (const bool motion : {false, true}) {
    std::vector<float> curve[2];
    for (int pass = 0; pass < 2; ++pass) {
      TrainJob j = tiny_job(dir.file(motion ? "motion.h5" : "shape.h5"), dir.file("p" + std::to_string(pass) + ".h5"),
                            motion);
      j.settings.epochs = motion ? 100 : 150;
      j.settings.precision = pass == 0 ? "fp32" : "bf16";
      if (motion) {
        j.shape_input = dir.file("shape.h5");
        train_motion_prior(j);
      } else {
        train_shape_prior(j);
      }
      curve[pass] = h5::Reader(j.output).read_f32("loss").data;
    }
    ASSERT_EQ(curve[0].size(), curve[1].size());
    const double worst = test::worst_window_difference(curve[0], curve[1], 10);  // windows of 10 epochs
    std::printf("%s loss fp32 %.4f -> %.4f, bf16 %.4f -> %.4f, worst 10-epoch difference %.1f%%\n",
                motion ? "motion" : "shape", curve[0].front(), curve[0].back(), curve[1].front(), curve[1].back(),
                100 * worst);
    EXPECT_LT(worst, 0.10) << (motion ? "motion" : "shape");
    EXPECT_GT(worst, 0.0) << (motion ? "motion" : "shape");  // the bf16 path did run: its rounding changes the curve
  }
}
