// Diffusion math: schedule identities, forward noising statistics, DDIM with an oracle,
// sliding-window out-painting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/diffusion/ddim.hpp"
#include "common/diffusion/schedule.hpp"

using namespace dnf::diffusion;

TEST(DiffusionSchedule, LinearBetasAndAlphaBarProducts) {
  const auto s = Schedule::linear(500, 1e-4, 0.02);
  ASSERT_EQ(s.beta.size(), 500u);
  EXPECT_DOUBLE_EQ(s.beta.front(), 1e-4);
  EXPECT_NEAR(s.beta.back(), 0.02, 1e-15);
  for (int t = 1; t < 500; ++t) EXPECT_NEAR(s.beta[t] - s.beta[t - 1], (0.02 - 1e-4) / 499, 1e-12);
  // alpha_bar_t = prod (1 - beta_s), computed independently in log space.
  double logsum = 0;
  for (int t = 0; t < 500; ++t) {
    logsum += std::log1p(-s.beta[t]);
    EXPECT_NEAR(s.alpha_bar[t], std::exp(logsum), 1e-12);
    EXPECT_NEAR(s.alpha_bar[t], (t ? s.alpha_bar[t - 1] : 1.0) * (1 - s.beta[t]), 1e-15);
  }
  // Series of the log: sum log(1 - b) = -sum b - sum b^2 / 2 - sum b^3 / 3 - ...; sum b = 250 * 0.0201.
  double sb = 0, sb2 = 0, sb3 = 0;
  for (double b : s.beta) sb += b, sb2 += b * b, sb3 += b * b * b;
  EXPECT_NEAR(sb, 250 * (1e-4 + 0.02), 1e-12);
  EXPECT_NEAR(std::log(s.alpha_bar.back()), -sb - sb2 / 2 - sb3 / 3, 1e-5);
  EXPECT_LT(s.alpha_bar.back(), 0.01);  // mostly noise at T (sqrt(abar) ~ 0.08)
  EXPECT_EQ(s.abar(-1), 1.0);
}

TEST(DiffusionSchedule, StridedSubsetsAreDescendingAndCoverTheEnds) {
  const auto s = Schedule::linear(500, 1e-4, 0.02);
  for (int64_t n : {1, 2, 7, 50, 499, 500, 1000}) {
    const auto st = s.strided(n);
    EXPECT_EQ(int64_t(st.size()), std::min<int64_t>(n, 500)) << n;
    EXPECT_EQ(st.front(), 499);
    if (n > 1) {
      EXPECT_EQ(st.back(), 0);
    }
    for (size_t i = 1; i < st.size(); ++i) EXPECT_LT(st[i], st[i - 1]);
  }
}

TEST(DiffusionSchedule, ForwardNoisingHasTheRightMeanAndVariance) {
  const auto s = Schedule::linear(100, 1e-4, 0.02);
  auto gen = make_generator(3);
  const int64_t n = 200000;
  auto x0 = torch::full({n, 1}, 2.0f);
  for (int64_t t : {0, 10, 50, 99}) {
    auto noise = torch::randn({n, 1}, gen);
    auto xt = s.q_sample(x0, torch::full({n}, t, torch::kLong), noise);
    const double ab = s.alpha_bar[t];
    EXPECT_NEAR(xt.mean().item<double>(), 2.0 * std::sqrt(ab), 0.01) << t;
    EXPECT_NEAR(xt.var().item<double>(), 1.0 - ab, 0.01) << t;
    // Per-row steps and the scalar form agree.
    EXPECT_TRUE(torch::allclose(xt, s.q_sample(x0, t, noise)));
  }
  // t = -1 keeps a row clean.
  auto clean = s.q_sample(x0.narrow(0, 0, 4), torch::full({4}, -1, torch::kLong), torch::randn({4, 1}, gen));
  EXPECT_TRUE(torch::equal(clean, x0.narrow(0, 0, 4)));
}

TEST(DiffusionDdim, OracleRecoversX0ForAnyStepSubset) {
  const auto s = Schedule::linear(500, 1e-4, 0.02);
  auto gen = make_generator(5);
  auto x0 = torch::randn({4, 9}, gen, torch::kFloat).to(torch::kDouble);
  auto eps = torch::randn({4, 9}, gen, torch::kFloat).to(torch::kDouble);
  for (int64_t n : {1, 3, 10, 50, 500}) {
    const auto steps = s.strided(n);
    int calls = 0;
    // The oracle returns the true x0; the trajectory then stays on x_t = sqrt(ab) x0 + sqrt(1-ab) eps.
    Denoiser oracle = [&](const torch::Tensor& xt, int64_t t) {
      EXPECT_TRUE(torch::allclose(xt, s.q_sample(x0, t, eps), 1e-9, 1e-9)) << "step " << t;
      ++calls;
      return x0;
    };
    auto out = ddim_sample(s, oracle, s.q_sample(x0, steps.front(), eps), steps);
    EXPECT_EQ(calls, int(steps.size()));
    EXPECT_TRUE(torch::allclose(out, x0, 1e-10, 1e-10)) << n;
  }
  // Also for a hand-picked irregular subset.
  std::vector<int64_t> odd{499, 377, 20, 19, 3};
  Denoiser oracle = [&](const torch::Tensor&, int64_t) { return x0; };
  EXPECT_TRUE(torch::allclose(ddim_sample(s, oracle, s.q_sample(x0, 499, eps), odd), x0, 1e-10, 1e-10));
}

TEST(DiffusionDdim, StepMatchesTheSpecFormula) {
  const auto s = Schedule::linear(50, 1e-4, 0.02);
  auto xt = torch::tensor({0.3, -1.2}, torch::kDouble), x0 = torch::tensor({0.5, 0.1}, torch::kDouble);
  const double ab = s.alpha_bar[30], abp = s.alpha_bar[20];
  auto eps = (xt / std::sqrt(ab) - x0) / std::sqrt(1 / ab - 1);
  auto expect = std::sqrt(abp) * x0 + std::sqrt(1 - abp) * eps;
  EXPECT_TRUE(torch::allclose(ddim_step(s, xt, x0, 30, 20), expect, 1e-12, 1e-12));
}

namespace {
// The exact (Bayes) x0 denoiser for smooth motions: per dimension, the frames of a window are
// a Gaussian process x0 ~ N(0, K), K_ij = exp(-(i - j)^2 / (2 l^2)). Given x_t = sqrt(ab) x0 +
// sqrt(1 - ab) eps: E[x0 | x_t] = sqrt(ab) K (ab K + (1 - ab) I)^-1 x_t. It couples the frames,
// so the context steers the new frames, as a trained model would.
torch::Tensor smooth_posterior(const Schedule& s, const torch::Tensor& w, int64_t t, double l) {
  const int64_t n = w.size(1);
  const double ab = s.abar(t);
  auto f = torch::arange(n, torch::kDouble);
  auto K = torch::exp(-(f.view({-1, 1}) - f.view({1, -1})).pow(2) / (2 * l * l));
  auto P = (std::sqrt(ab) * torch::linalg_solve(ab * K + (1 - ab) * torch::eye(n, torch::kDouble), K).t()).to(torch::kFloat);
  return torch::einsum("ij,bjd->bid", {P, w});
}
}  // namespace

TEST(DiffusionOutpaint, EighteenFramesFromWindowsOfSixWithContextTwo) {
  const auto s = Schedule::linear(100, 1e-4, 0.02);
  const auto steps = s.strided(20);
  const int64_t W = 6, c = 2, D = 3, frames = 18, B = 6;
  std::vector<torch::Generator> gens;
  for (int64_t b = 0; b < B; ++b) gens.push_back(make_generator(1 + b));
  std::vector<torch::Tensor> contexts;
  std::vector<int64_t> starts;
  std::vector<std::vector<torch::Tensor>> noised(8);
  OutpaintTrace trace;
  trace.on_pass = [&](int pass, int64_t start, const torch::Tensor& ctx) {
    starts.push_back(start);
    contexts.push_back(ctx.clone());
  };
  trace.on_step = [&](int pass, int64_t t, const torch::Tensor& w) {
    if (pass > 0) noised[pass].push_back(w.slice(1, 0, c).clone());
  };
  Denoiser net = [&](const torch::Tensor& x, int64_t t) { return smooth_posterior(s, x, t, 3.0); };
  auto out = outpaint_sample(s, net, W, D, frames, c, steps, gens, &trace);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{B, frames, D}));
  // 6 + 4 + 4 + 4 = 18: three passes after the first, starting at frames 6, 10, 14.
  ASSERT_EQ(starts, (std::vector<int64_t>{6, 10, 14}));
  for (size_t p = 0; p < starts.size(); ++p) {
    // The context of each pass is the previous c generated frames.
    EXPECT_TRUE(torch::equal(contexts[p], out.slice(1, starts[p] - c, starts[p])));
    // Its slots hold the context noised to each step: the implied noise is unit-variance and
    // fresh at every step.
    const auto& ns = noised[p + 1];
    ASSERT_EQ(ns.size(), steps.size());
    std::vector<torch::Tensor> implied;
    for (size_t i = 0; i < steps.size(); ++i) {
      const double ab = s.alpha_bar[steps[i]];
      implied.push_back((ns[i] - std::sqrt(ab) * contexts[p]) / std::sqrt(1 - ab));
    }
    EXPECT_FALSE(torch::allclose(implied[0], implied[1]));
    auto all = torch::stack(implied);
    EXPECT_NEAR(all.std().item<double>(), 1.0, 0.25);
  }
  // Continuity: frame-to-frame steps across window boundaries are no larger than within windows.
  auto diffs = (out.slice(1, 1, frames) - out.slice(1, 0, frames - 1)).norm(2, 2);  // (B, 17)
  for (int64_t b = 0; b < B; ++b) {
    double within = 0, across = 0;
    for (int64_t f = 1; f < frames; ++f) {
      const double d = diffs[b][f - 1].item<double>();
      const bool boundary = f == 6 || f == 10 || f == 14;
      (boundary ? across : within) = std::max(boundary ? across : within, d);
    }
    EXPECT_LE(across, 1.5 * within + 1e-6) << b;
  }
  // Same generators -> same result (determinism per item).
  std::vector<torch::Generator> again;
  for (int64_t b = 0; b < B; ++b) again.push_back(make_generator(1 + b));
  EXPECT_TRUE(torch::equal(outpaint_sample(s, net, W, D, frames, c, steps, again), out));
  // Item 1 does not depend on item 0 being in the batch.
  std::vector<torch::Generator> solo{make_generator(2)};
  EXPECT_TRUE(torch::allclose(outpaint_sample(s, net, W, D, frames, c, steps, solo)[0], out[1], 1e-5, 1e-5));
}

TEST(DiffusionOutpaint, ShortRequestsUseOneWindow) {
  const auto s = Schedule::linear(20, 1e-4, 0.02);
  std::vector<torch::Generator> gens{make_generator(9)};
  Denoiser net = [](const torch::Tensor& x, int64_t) { return torch::zeros_like(x); };
  auto out = outpaint_sample(s, net, 6, 4, 4, 2, s.strided(5), gens);
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{1, 4, 4}));
  EXPECT_TRUE(torch::allclose(out, torch::zeros_like(out)));
}

namespace {
// A memorised training set: every 6-frame window (and its reverse) of a periodic motion
// x(f) = sin(2 pi f / 8 + phase_d), d < 5, over 16 frames. Every window has a continuation in
// the set, so an exact sampler continues every context without a jump.
torch::Tensor periodic_windows() {
  auto phase = torch::linspace(0.0, 5.0, 5, torch::kFloat).view({1, -1});
  auto x = torch::sin(2 * M_PI / 8 * torch::arange(16, torch::kFloat).view({-1, 1}) + phase);  // (16, 5)
  std::vector<torch::Tensor> w;
  for (int64_t st = 0; st + 6 <= 16; ++st) {
    w.push_back(x.narrow(0, st, 6));
    w.push_back(x.narrow(0, st, 6).flip({0}));
  }
  return torch::stack(w);  // (22, 6, 5)
}

// Boundary (frames 6, 10, 14) and within-window frame-to-frame steps of (B, 18, D) sequences.
std::pair<std::vector<double>, std::vector<double>> boundary_steps(const torch::Tensor& out) {
  auto d = (out.slice(1, 1, 18) - out.slice(1, 0, 17)).norm(2, 2);
  std::vector<double> across, within;
  for (int64_t b = 0; b < out.size(0); ++b)
    for (int64_t f = 1; f < 18; ++f) (f == 6 || f == 10 || f == 14 ? across : within).push_back(d[b][f - 1].item<double>());
  return {across, within};
}
double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }
double max(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }
}  // namespace

// The exact (Bayes) x0 denoiser of the memorised set, in both context modes. renoise (SPEC 6):
// the context is only seen noised, so even this exact denoiser settles the new frames on a
// window the noised context merely allows, and boundaries jump. clean: the context frames are
// observed exactly, and every pass continues its context.
TEST(DiffusionOutpaint, CleanContextContinuesEveryWindowWithAnExactDenoiser) {
  const auto s = Schedule::linear(100, 1e-4, 0.1);
  const auto steps = s.strided(25);
  const auto X = periodic_windows();
  const int64_t W = 6, c = 2, D = 5;
  // Posterior mean over the set: noisy frames weigh by the forward process at step t; clean
  // frames (the first `clean` slots) must match, modelled as observed with noise 1e-3.
  WindowDenoiser exact = [&](const torch::Tensor& x, int64_t t, int64_t clean) {
    const double ab = s.abar(t);
    auto noisy = (x.slice(1, clean, W).unsqueeze(1) - std::sqrt(ab) * X.slice(1, clean, W).unsqueeze(0)).pow(2).sum({2, 3});
    auto logw = -noisy / (2 * (1 - ab));
    if (clean > 0) logw = logw - (x.slice(1, 0, clean).unsqueeze(1) - X.slice(1, 0, clean).unsqueeze(0)).pow(2).sum({2, 3}) / 2e-6;
    return torch::einsum("bk,kfd->bfd", {torch::softmax(logw, 1), X});
  };
  // In the clean mode the network sees the context itself at every step.
  torch::Tensor ctx;
  int64_t exact_slots = 0, steps_seen = 0;
  OutpaintTrace trace;
  trace.on_pass = [&](int, int64_t, const torch::Tensor& context) { ctx = context.clone(); };
  trace.on_step = [&](int pass, int64_t, const torch::Tensor& w) {
    if (pass == 0) return;
    ++steps_seen;
    exact_slots += torch::equal(w.slice(1, 0, c), ctx);
  };
  auto run = [&](ContextMode mode, const OutpaintTrace* tr) {
    std::vector<torch::Generator> gens;
    for (int64_t b = 0; b < 16; ++b) gens.push_back(make_generator(40 + b));
    return outpaint_sample(s, exact, W, D, 18, c, steps, gens, mode, tr);
  };
  const auto clean = boundary_steps(run(ContextMode::clean, &trace));
  EXPECT_EQ(steps_seen, 3 * int64_t(steps.size()));
  EXPECT_EQ(exact_slots, steps_seen);
  const auto renoise = boundary_steps(run(ContextMode::renoise, nullptr));
  std::printf("exact denoiser, boundary steps: clean mean %.3f max %.3f; renoise mean %.3f max %.3f; within (clean) mean %.3f max %.3f\n",
              mean(clean.first), max(clean.first), mean(renoise.first), max(renoise.first), mean(clean.second),
              max(clean.second));
  EXPECT_LE(max(clean.first), max(clean.second) + 1e-4);
  EXPECT_NEAR(mean(clean.first), mean(clean.second), 0.1 * mean(clean.second));
  // The contrast that makes the clean mode worth having (SPEC's procedure with a perfect model).
  EXPECT_GT(max(renoise.first), 1.5 * max(renoise.second));
}

TEST(DiffusionDdim, EtaOneGivesTheDdpmPosteriorSpread) {
  const auto s = Schedule::linear(500, 1e-4, 0.02);
  for (int64_t t : {1, 10, 250, 499}) {
    const double expect = std::sqrt(s.beta[t] * (1 - s.alpha_bar[t - 1]) / (1 - s.alpha_bar[t]));
    EXPECT_NEAR(ddim_sigma(s, t, t - 1, 1.0), expect, 1e-12) << t;
    EXPECT_NEAR(ddim_sigma(s, t, t - 1, 0.5), 0.5 * expect, 1e-12) << t;
    EXPECT_EQ(ddim_sigma(s, t, t - 1, 0.0), 0.0);
  }
  EXPECT_EQ(ddim_sigma(s, 3, -1, 1.0), 0.0);  // the last step adds no noise
  auto x = torch::tensor({0.3, -1.2}, torch::kDouble), x0 = torch::tensor({0.5, 0.1}, torch::kDouble);
  EXPECT_TRUE(torch::equal(ddim_step(s, x, x0, 30, 20, 0.0, torch::ones({2}, torch::kDouble)), ddim_step(s, x, x0, 30, 20)));
}

TEST(DiffusionDdim, StochasticStepsKeepTheForwardMarginalsAndEndAtX0) {
  // With an exact denoiser every intermediate x_t must be distributed as q(x_t | x0) for any eta:
  // (x_t - sqrt(ab) x0) / sqrt(1 - ab) ~ N(0, 1) (a wrong noise split would shrink or blow it up).
  const auto s = Schedule::linear(500, 1e-4, 0.02);
  const int64_t n = 4000;
  auto gen = make_generator(9);
  auto x0 = torch::randn({n, 1}, gen, torch::kFloat).to(torch::kDouble);
  std::vector<torch::Generator> gens;
  for (int64_t i = 0; i < n; ++i) gens.push_back(make_generator(100 + i));
  const auto steps = s.strided(20);
  for (double eta : {0.5, 1.0}) {
    int checked = 0;
    Denoiser oracle = [&](const torch::Tensor& xt, int64_t t) {
      const auto z = (xt - std::sqrt(s.abar(t)) * x0) / std::sqrt(1 - s.abar(t));
      EXPECT_NEAR(z.mean().item<double>(), 0.0, 0.06) << "eta " << eta << " step " << t;
      EXPECT_NEAR(z.var().item<double>(), 1.0, 0.08) << "eta " << eta << " step " << t;
      ++checked;
      return x0;
    };
    auto start = per_item_noise(gens, {1}).to(torch::kDouble);
    const auto x_T = s.q_sample(x0, steps.front(), start);
    const auto out = ddim_sample(s, oracle, x_T, steps, eta, gens);
    EXPECT_EQ(checked, int(steps.size()));
    EXPECT_TRUE(torch::allclose(out, x0, 1e-6, 1e-6)) << eta;
  }
  // Fresh noise was drawn: the path differs from the deterministic one (which stays on one eps).
  const auto eps = torch::randn({n, 1}, gen, torch::kFloat).to(torch::kDouble);
  double drift = 0;
  Denoiser watch = [&](const torch::Tensor& xt, int64_t t) {
    drift = std::max(drift, (xt - s.q_sample(x0, t, eps)).abs().max().item<double>());
    return x0;
  };
  ddim_sample(s, watch, s.q_sample(x0, steps.front(), eps), steps, 1.0, gens);
  EXPECT_GT(drift, 0.1);
}
