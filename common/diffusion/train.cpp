// Training the shape and motion diffusion transformers (SPEC 5).
#include "common/diffusion/train.hpp"

#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "common/cli/program.hpp"
#include "common/diffusion/features.hpp"
#include "common/diffusion/prior.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/checkpoint.hpp"
#include "common/nn/device.hpp"

namespace dnf::diffusion {

TrainSettings TrainSettings::from_json(const nlohmann::json& j, bool motion, const std::string& where) {
  TrainSettings s;
  auto get = [&](const char* key, auto& v) {
    if (!j.contains(key)) throw InputError(std::string("preset has no value for '") + key + "'", where);
    try {
      v = j.at(key).get<std::decay_t<decltype(v)>>();
    } catch (const std::exception&) {
      throw InputError(std::string("preset value '") + key + "' has the wrong type", where);
    }
  };
  get("width", s.width);
  get("blocks", s.blocks);
  get("heads", s.heads);
  get("timesteps", s.timesteps);
  get("beta_start", s.beta_start);
  get("beta_end", s.beta_end);
  get("epochs", s.epochs);
  get("batch", s.batch);
  get("lr", s.lr);
  get("weight_decay", s.weight_decay);
  get("lr_decay", s.lr_decay);
  get("lr_decay_every", s.lr_decay_every);
  get("standardize", s.standardize);
  if (motion) {
    get("window", s.window);
    get("condition", s.condition);
    get("reverse", s.reverse);
    get("jitter_max_step", s.jitter_max_step);
    get("context_training", s.context_training);
    if (!(s.context_training >= 0 && s.context_training <= 1)) throw UsageError("--context-training must be in [0, 1]");
    if (s.context_training > 0 && s.window < 2) throw UsageError("--context-training needs a window of at least 2 frames");
    if (s.window < 1) throw UsageError("--window must be >= 1");
    if (s.condition != "tokens" && s.condition != "latent")
      throw UsageError("--condition must be 'tokens' or 'latent', not '" + s.condition + "'");
    if (s.jitter_max_step < 0 || s.jitter_max_step > s.timesteps)
      throw UsageError("--jitter-max-step must be in [0, timesteps]");
  }
  if (s.width < 1 || s.heads < 1 || s.width % s.heads != 0) throw UsageError("--width must be a positive multiple of --heads");
  if (s.blocks < 0 || s.epochs < 0 || s.batch < 1 || s.lr_decay_every < 1 || s.timesteps < 1)
    throw UsageError("blocks, epochs >= 0; batch, lr-decay-every, timesteps >= 1");
  if (!(s.beta_start > 0 && s.beta_start <= s.beta_end && s.beta_end < 1))
    throw UsageError("betas must satisfy 0 < beta-start <= beta-end < 1");
  if (!(s.lr > 0) || s.weight_decay < 0 || !(s.lr_decay > 0)) throw UsageError("lr > 0, weight-decay >= 0, lr-decay > 0");
  return s;
}

double TrainSettings::lr_at(int64_t epoch) const {
  return lr * std::pow(lr_decay, double(epoch / lr_decay_every));
}

namespace {

DiffusionConfig diffusion_config(const TrainSettings& s) {
  DiffusionConfig d;
  d.timesteps = s.timesteps;
  d.beta_start = s.beta_start;
  d.beta_end = s.beta_end;
  return d;
}

std::vector<int64_t> permutation(int64_t n, std::mt19937_64& rng) {
  std::vector<int64_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

h5::Provenance provenance(const TrainJob& job, const std::string& format) {
  h5::Provenance prov;
  prov.format = format;
  prov.producer = cli::program_name() + " (dnf4d 0.1.0)";
  prov.command = job.command;
  prov.config = job.config;
  prov.seed = job.seed;
  return prov;
}

// The shared loop: `examples` training items; `loss_of(batch indices, generator)` returns the
// step's loss. All randomness of a step comes from a generator seeded from the loop's rng, so a
// resumed run continues bit-identically.
// After training, `write_output(loss curve)` writes the output; then the checkpoint is removed.
template <class LossFn, class WriteFn>
TrainReport run_training(const TrainJob& job, torch::nn::Module& net, int64_t examples, const nlohmann::json& fingerprint,
                         LossFn loss_of, WriteFn write_output) {
  const TrainSettings& s = job.settings;
  // Weight decay on the linear weights only; biases, LayerNorms and the learned embeddings are
  // not decayed (as the reference's configure_optimizers).
  std::vector<torch::Tensor> decay, no_decay;
  for (const auto& p : net.named_parameters()) {
    const std::string& n = p.key();
    const bool embedding = n == "position" || n == "frame" || n == "condition_position";
    (p.value().dim() == 2 && !embedding ? decay : no_decay).push_back(p.value());
  }
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(decay, std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(s.lr).weight_decay(s.weight_decay)));
  groups.emplace_back(no_decay, std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(s.lr).weight_decay(0.0)));
  torch::optim::AdamW opt(std::move(groups), torch::optim::AdamWOptions(s.lr).weight_decay(s.weight_decay));
  nn::Checkpoint ckpt(nn::checkpoint_path(job.checkpoint, job.output));
  ckpt.add("net", net);
  ckpt.add("optimizer", opt);
  nn::TrainingLoop loop(ckpt, job.checkpoint, fingerprint, job.seed);
  loop.start();
  nn::TrainingState& st = loop.state();
  const int64_t B = s.batch;
  const int64_t steps_per_epoch = (examples + B - 1) / B;
  cli::Progress progress(cli::program_name(), s.epochs);
  const double t0 = cli::now_seconds();
  const int64_t step0 = st.step;
  net.train();
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(s.lr_at(epoch));
    std::mt19937_64 erng = nn::epoch_rng(job.seed, epoch);
    const std::vector<int64_t> order = permutation(examples, erng);
    for (int64_t b = st.epoch_step; b < steps_per_epoch; ++b) {
      // A full batch every step; with fewer examples than the batch, examples repeat (with
      // their own t and noise).
      std::vector<int64_t> idx(B);
      for (int64_t k = 0; k < B; ++k) idx[k] = order[(b * B + k) % examples];
      torch::Generator gen = make_generator(st.rng());
      torch::Tensor loss = loss_of(idx, gen);
      opt.zero_grad();
      loss.backward();
      opt.step();
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(loss.item<double>());
    }
    char status[96];
    std::snprintf(status, sizeof status, "loss %.5f", st.epoch_step > 0 ? st.epoch_loss_sum / st.epoch_step : 0.0);
    progress.update(epoch + 1, status);
  }
  progress.finish();
  TrainReport rep;
  rep.seconds = cli::now_seconds() - t0;
  rep.epochs = st.epoch;
  rep.steps = st.step;
  rep.examples = examples;
  rep.parameters = parameter_count(net);
  rep.final_loss = st.loss_history.empty() ? 0.0 : st.loss_history.back();
  rep.steps_per_second = rep.seconds > 0 ? double(st.step - step0) / rep.seconds : 0.0;
  net.eval();
  write_output(std::vector<float>(st.loss_history.begin(), st.loss_history.end()));
  loop.finish();
  return rep;
}

// Draws t uniformly in [0, T) and noise for a batch (B, ...) from `gen`.
std::pair<torch::Tensor, torch::Tensor> draw_t_noise(const Schedule& sch, const torch::Tensor& x0, torch::Generator& gen) {
  auto t = torch::randint(0, sch.steps, {x0.size(0)}, gen, torch::kLong);
  auto noise = torch::randn(x0.sizes(), gen, torch::kFloat);
  return {t, noise};
}

}  // namespace

TrainReport train_shape_prior(const TrainJob& job) {
  io::check_output_path(job.output, job.force);
  nn::configure_threads(job.threads);
  const torch::Device device = nn::select_device(job.device);
  const TrainSettings& s = job.settings;
  const FeatureSet data = read_shape_features(job.input);
  const int64_t I = data.features.size(0);

  ShapePrior prior;
  prior.config.layout = data.layout;
  prior.config.width = s.width;
  prior.config.blocks = s.blocks;
  prior.config.heads = s.heads;
  prior.diffusion = diffusion_config(s);
  if (s.standardize) prior.stats = Standardizer::fit(data.features);
  torch::manual_seed(job.seed);
  prior.net = ShapeTransformer(prior.config);
  prior.net->to(device);
  const Schedule sch = prior.diffusion.schedule();
  const torch::Tensor x_all = prior.stats.apply(data.features).to(device);  // (I, D)

  const nlohmann::json fingerprint = {{"format", "dnf.shape-prior"}, {"model", prior.config.to_json()},
                                      {"diffusion", prior.diffusion.to_json()}, {"names", data.names},
                                      {"seed", job.seed}, {"batch", s.batch}, {"standardize", s.standardize}};
  auto loss_of = [&](const std::vector<int64_t>& idx, torch::Generator& gen) {
    auto x0 = x_all.index_select(0, torch::tensor(idx, torch::kLong).to(device));
    auto [t, noise] = draw_t_noise(sch, x0, gen);
    auto xt = sch.q_sample(x0, t, noise.to(device));
    return x0_loss(prior.net->forward(xt, t.to(device)), x0);
  };
  auto write = [&](std::vector<float> loss) {
    prior.loss = std::move(loss);
    prior.net->to(torch::kCPU);
    h5::Writer w(job.output, provenance(job, "dnf.shape-prior"), job.force);
    write_prior(w, prior);
    w.commit();
  };
  TrainReport rep = run_training(job, *prior.net, I, fingerprint, loss_of, write);
  return rep;
}

TrainReport train_motion_prior(const TrainJob& job) {
  io::check_output_path(job.output, job.force);
  if (job.shape_input.empty()) throw UsageError("train-motion needs --shape SHAPE-DICT.h5 (the condition)");
  nn::configure_threads(job.threads);
  const torch::Device device = nn::select_device(job.device);
  const TrainSettings& s = job.settings;
  const FeatureSet motion = read_motion_features(job.input);
  const FeatureSet shape = read_shape_features(job.shape_input);
  const int64_t I = motion.features.size(0), F = motion.features.size(1), W = s.window;
  if (F < W)
    throw InputError("sequences have " + std::to_string(F) + " frames, fewer than the window of " + std::to_string(W),
                     job.input, "lower --window or use longer sequences");

  MotionPrior prior;
  prior.config.layout = motion.layout;
  prior.config.shape_layout = shape.layout;
  prior.config.window = W;
  prior.config.width = s.width;
  prior.config.blocks = s.blocks;
  prior.config.heads = s.heads;
  prior.config.condition = s.condition;
  prior.config.clean_context = s.context_training > 0;
  prior.diffusion = diffusion_config(s);
  // The condition of each sequence: its shape feature (tokens) or its shape code (latent).
  torch::Tensor cond = select_by_name(shape, motion.names).narrow(1, 0, prior.config.condition_dim());
  if (s.standardize) {
    prior.stats = Standardizer::fit(motion.features);
    prior.condition_stats = Standardizer::fit(cond);
  }
  torch::manual_seed(job.seed);
  prior.net = MotionTransformer(prior.config);
  prior.net->to(device);
  const Schedule sch = prior.diffusion.schedule();
  const torch::Tensor x_all = prior.stats.apply(motion.features).to(device);  // (I, F, D)
  const torch::Tensor c_all = prior.condition_stats.apply(cond).to(device);    // (I, Dc)

  // Every W-frame window of every sequence, plus each reversed.
  struct Window { int64_t seq, start; bool reversed; };
  std::vector<Window> windows;
  for (int64_t i = 0; i < I; ++i)
    for (int64_t st = 0; st + W <= F; ++st) {
      windows.push_back({i, st, false});
      if (s.reverse) windows.push_back({i, st, true});
    }

  const nlohmann::json fingerprint = {{"format", "dnf.motion-prior"}, {"model", prior.config.to_json()},
                                      {"diffusion", prior.diffusion.to_json()}, {"names", motion.names},
                                      {"seed", job.seed}, {"batch", s.batch}, {"standardize", s.standardize},
                                      {"reverse", s.reverse}, {"jitter_max_step", s.jitter_max_step},
                                      {"context_training", s.context_training}};
  auto loss_of = [&](const std::vector<int64_t>& idx, torch::Generator& gen) {
    std::vector<torch::Tensor> xs, cs;
    for (int64_t k : idx) {
      const Window& w = windows[k];
      auto x = x_all[w.seq].narrow(0, w.start, W);
      xs.push_back(w.reversed ? x.flip({0}) : x);
      cs.push_back(c_all[w.seq]);
    }
    auto x0 = torch::stack(xs), c = torch::stack(cs);
    auto [t, noise] = draw_t_noise(sch, x0, gen);
    if (s.jitter_max_step > 0) {
      // Condition jitter (supplement 2.2): j uniform in [0, J]; j = 0 keeps the condition clean,
      // j >= 1 noises it to diffusion step j - 1.
      auto j = torch::randint(0, s.jitter_max_step + 1, {c.size(0)}, gen, torch::kLong) - 1;
      c = sch.q_sample(c, j, torch::randn(c.sizes(), gen, torch::kFloat).to(device));
    }
    auto xt = sch.q_sample(x0, t, noise.to(device));
    if (s.context_training == 0) return x0_loss(prior.net->forward(xt, t.to(device), c), x0);
    // Clean-context windows: the first c frames clean and at step 0, the loss over the others.
    const int64_t B = x0.size(0);
    auto chosen = torch::rand({B}, gen) < s.context_training;
    auto frames = torch::randint(1, W, {B}, gen, torch::kLong);
    auto clean = (torch::arange(W, torch::kLong).view({1, W}) < (frames * chosen).view({B, 1}));  // (B, W)
    auto tf = torch::where(clean, torch::zeros({1}, torch::kLong), t.view({B, 1}).expand({B, W}));
    clean = clean.to(device);
    xt = torch::where(clean.unsqueeze(2), x0, xt);
    auto err = (prior.net->forward(xt, tf.to(device), c) - x0).pow(2);
    auto noisy = (~clean).to(err.scalar_type()).unsqueeze(2);  // (B, W, 1)
    return (err * noisy).sum() / (noisy.sum() * x0.size(2));
  };
  auto write = [&](std::vector<float> loss) {
    prior.loss = std::move(loss);
    prior.net->to(torch::kCPU);
    h5::Writer w(job.output, provenance(job, "dnf.motion-prior"), job.force);
    write_prior(w, prior);
    w.commit();
  };
  TrainReport rep = run_training(job, *prior.net, int64_t(windows.size()), fingerprint, loss_of, write);
  return rep;
}

}  // namespace dnf::diffusion
