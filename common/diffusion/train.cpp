// Training the shape and motion diffusion transformers (supplement sec. 1.2-1.3).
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
#include "common/nn/field.hpp"
#include "common/nn/flat_parameters.hpp"
#include "common/nn/step.hpp"

namespace dnf::diffusion {



TrainSettings TrainSettings::from_json(const nlohmann::json& j, bool motion, const std::string& where) {
  TrainSettings s;
  try {
    s.width = j.at("width");
    s.blocks = j.at("blocks");
    s.heads = j.at("heads");
    s.timesteps = j.at("timesteps");
    s.beta_start = j.at("beta_start");
    s.beta_end = j.at("beta_end");
    s.epochs = j.at("epochs");
    s.batch = j.at("batch");
    s.lr = j.at("lr");
    s.weight_decay = j.at("weight_decay");
    s.lr_decay = j.at("lr_decay");
    s.lr_decay_every = j.at("lr_decay_every");
    s.standardize = j.at("standardize");
    s.decay_all = j.at("decay_all");
    s.precision = j.at("precision");
    s.init = j.at("init");
    if (motion) {
      s.window = j.at("window");
      s.condition = j.at("condition");
      s.reverse = j.at("reverse");
      s.jitter_max_step = j.at("jitter_max_step");
      s.context_training = j.at("context_training");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("preset section is incomplete or mistyped: ") + e.what(), where);
  }
  // Checks across keys (each key's own range is checked by the preset options).
  if (s.width % s.heads != 0) throw UsageError("--width " + std::to_string(s.width) + " must be a multiple of --heads " + std::to_string(s.heads));
  if (s.beta_start > s.beta_end) throw UsageError("--beta-start must not exceed --beta-end");
  if (motion) {
    if (s.context_training > 0 && s.window < 2) throw UsageError("--context-training needs a window of at least 2 frames");
    if (s.jitter_max_step > s.timesteps) throw UsageError("--jitter-max-step must be in [0, timesteps]");
  }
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


h5::Provenance provenance(const TrainJob& job) { return cli::provenance(job.config, job.seed, job.command); }

// One step's batch, drawn on every rank from the same generator: the clean and noised features,
// the steps, the condition and optional per-frame loss weights.
struct DiffusionBatch {
  torch::Tensor x0, xt, t, cond;  // (B, ...); t: (B) or per frame (B, W); cond undefined for shape
  torch::Tensor weight;           // (B, W, 1) 0/1 loss mask, or undefined (every element counts)
  double denominator = 1;         // elements the batch's mean is over
};

// The shared loop: `examples` training items; `draw(batch indices, generator)` makes a step's
// batch and `predict(batch, lo, n)` the model's x0 for its rows [lo, lo + n). All randomness of
// a step comes from a generator seeded from the loop's rng, so a resumed run continues
// bit-identically; the batch is split into micro-batches (--memory, --chunk) and over ranks.
// After training, `write_output(loss curve)` writes the output (rank 0); then the checkpoint is
// removed.
template <class DrawFn, class PredictFn, class WriteFn>
TrainReport run_training(const TrainJob& job, torch::nn::Module& net, int64_t examples, const nlohmann::json& fingerprint,
                         double bytes_per_example, DrawFn draw, PredictFn predict, WriteFn write_output,
                         torch::Device device) {
  const TrainSettings& s = job.settings;
  // The released training decays every parameter (torch.optim.AdamW(self.parameters()));
  // decay_all = false decays the linear weights only, not biases, LayerNorms and the learned
  // embeddings (the usual transformer practice, our default for the small presets).
  std::vector<torch::Tensor> decay, no_decay;
  for (const auto& p : net.named_parameters()) {
    const std::string& n = p.key();
    const bool embedding = n == "position" || n == "frame" || n == "condition_position";
    (s.decay_all || (p.value().dim() == 2 && !embedding) ? decay : no_decay).push_back(p.value());
  }
  // The optimiser updates each group through a few flat buffers (nn::FlatParameters).
  nn::FlatParameters flat({decay, no_decay});
  std::vector<torch::optim::OptimizerParamGroup> groups;
  groups.emplace_back(flat.buffers(0),
                      std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(s.lr).weight_decay(s.weight_decay)));
  groups.emplace_back(flat.buffers(1),
                      std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(s.lr).weight_decay(0.0)));
  torch::optim::AdamW opt(std::move(groups), torch::optim::AdamWOptions(s.lr).weight_decay(s.weight_decay));
  nn::Checkpoint ckpt(nn::checkpoint_path(job.checkpoint, job.output));
  ckpt.add("net", net);
  ckpt.add("optimizer", opt);
  nn::StepRunner runner(job.scale, device, "examples");
  // The optimiser's state has one entry per buffer: checkpoints of the per-parameter layout
  // (earlier dnf4d builds) do not resume into it.
  nlohmann::json fp = fingerprint;
  fp["optimizer"] = "adamw-flat";
  nn::TrainingLoop loop(ckpt, job.checkpoint, fp, job.seed);
  loop.set_writer(runner.is_root());
  loop.start();
  flat.gather();  // a resumed net's parameters were replaced by the loaded ones
  nn::TrainingState& st = loop.state();
  const int64_t B = s.batch;
  const int64_t steps_per_epoch = (examples + B - 1) / B;
  const std::vector<torch::Tensor> buffers = flat.all_buffers();  // summed over the ranks each step
  const double fixed_bytes = 16.0 * double(parameter_count(net));
  cli::Progress progress(cli::program_name(), s.epochs);
  const double t0 = cli::now_seconds();
  const int64_t step0 = st.step;
  net.train();
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(s.lr_at(epoch));
    Rng erng = nn::epoch_rng(job.seed, epoch);
    const std::vector<int64_t> order = permutation(examples, erng);
    for (int64_t b = st.epoch_step; b < steps_per_epoch; ++b) {
      // A full batch every step; with fewer examples than the batch, examples repeat (with
      // their own t and noise).
      std::vector<int64_t> idx(B);
      for (int64_t k = 0; k < B; ++k) idx[k] = order[(b * B + k) % examples];
      torch::Generator gen = make_generator(st.rng.next());
      const DiffusionBatch batch = draw(idx, gen);
      const auto& chunks = runner.plan(B, 1, 1, bytes_per_example, fixed_bytes);
      opt.zero_grad();
      const double local = runner.backward(chunks, [&](const nn::Chunk& c) {
        const int64_t lo = c.item_lo, n = c.items();
        torch::Tensor err = (predict(batch, lo, n) - batch.x0.narrow(0, lo, n)).pow(2);
        if (batch.weight.defined()) err = err * batch.weight.narrow(0, lo, n);
        return err.sum() / batch.denominator;
      });
      const auto step = runner.reduce(local, buffers);
      opt.step();
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(step.loss, step.interrupted);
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
  if (runner.is_root()) write_output(std::vector<float>(st.loss_history.begin(), st.loss_history.end()));
  loop.finish();
  if (runner.is_root()) cli::info(runner.peak_memory());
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
  if (s.init == "normal") reference_init(*prior.net);
  prior.net->to(device);
  prior.net->set_compute_type(nn::compute_type_for(s.precision, device));
  nn::use_threads_for(prior.net->compute, device);
  const Schedule sch = prior.diffusion.schedule();
  const torch::Tensor x_all = prior.stats.apply(data.features).to(device);  // (I, D)

  const nlohmann::json fingerprint = {{"kind", "shape-prior"}, {"model", prior.config.to_json()},
                                      {"diffusion", prior.diffusion.to_json()}, {"names", data.names},
                                      {"seed", job.seed}, {"batch", s.batch}, {"standardize", s.standardize}};
  auto draw = [&](const std::vector<int64_t>& idx, torch::Generator& gen) {
    DiffusionBatch b;
    b.x0 = x_all.index_select(0, torch::tensor(idx, torch::kLong).to(device));
    auto [t, noise] = draw_t_noise(sch, b.x0, gen);
    b.t = t.to(device);
    b.xt = sch.q_sample(b.x0, t, noise.to(device));
    b.denominator = double(b.x0.numel());
    return b;
  };
  auto predict = [&](const DiffusionBatch& b, int64_t lo, int64_t n) {
    return prior.net->forward(b.xt.narrow(0, lo, n), b.t.narrow(0, lo, n));
  };
  auto write = [&](std::vector<float> loss) {
    prior.loss = std::move(loss);
    prior.net->to(torch::kCPU);
    h5::Writer w(job.output, provenance(job), job.force);
    write_prior(w, prior);
    w.commit();
  };
  TrainReport rep = run_training(job, *prior.net, I, fingerprint, bytes_per_example(prior.config), draw, predict, write,
                                 device);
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
  if (s.init == "normal") reference_init(*prior.net);
  prior.net->to(device);
  prior.net->set_compute_type(nn::compute_type_for(s.precision, device));
  nn::use_threads_for(prior.net->compute, device);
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

  const nlohmann::json fingerprint = {{"kind", "motion-prior"}, {"model", prior.config.to_json()},
                                      {"diffusion", prior.diffusion.to_json()}, {"names", motion.names},
                                      {"seed", job.seed}, {"batch", s.batch}, {"standardize", s.standardize},
                                      {"reverse", s.reverse}, {"jitter_max_step", s.jitter_max_step},
                                      {"context_training", s.context_training}};
  auto draw = [&](const std::vector<int64_t>& idx, torch::Generator& gen) {
    std::vector<torch::Tensor> xs, cs;
    for (int64_t k : idx) {
      const Window& w = windows[k];
      auto x = x_all[w.seq].narrow(0, w.start, W);
      xs.push_back(w.reversed ? x.flip({0}) : x);
      cs.push_back(c_all[w.seq]);
    }
    DiffusionBatch b;
    b.x0 = torch::stack(xs);
    b.cond = torch::stack(cs);
    auto [t, noise] = draw_t_noise(sch, b.x0, gen);
    if (s.jitter_max_step > 0) {
      // Condition jitter (supplement 2.2): j uniform in [0, J]; j = 0 keeps the condition clean,
      // j >= 1 noises it to diffusion step j - 1.
      auto j = torch::randint(0, s.jitter_max_step + 1, {b.cond.size(0)}, gen, torch::kLong) - 1;
      b.cond = sch.q_sample(b.cond, j, torch::randn(b.cond.sizes(), gen, torch::kFloat).to(device));
    }
    b.xt = sch.q_sample(b.x0, t, noise.to(device));
    b.t = t.to(device);
    b.denominator = double(b.x0.numel());
    if (s.context_training == 0) return b;
    // Clean-context windows: the first c frames clean and at step 0, the loss over the others.
    const int64_t B = b.x0.size(0);
    auto chosen = torch::rand({B}, gen) < s.context_training;
    auto frames = torch::randint(1, W, {B}, gen, torch::kLong);
    auto clean = (torch::arange(W, torch::kLong).view({1, W}) < (frames * chosen).view({B, 1}));  // (B, W)
    b.t = torch::where(clean, torch::zeros({1}, torch::kLong), t.view({B, 1}).expand({B, W})).to(device);
    clean = clean.to(device);
    b.xt = torch::where(clean.unsqueeze(2), b.x0, b.xt);
    b.weight = (~clean).to(torch::kFloat).unsqueeze(2);  // (B, W, 1)
    b.denominator = b.weight.sum().item<double>() * double(b.x0.size(2));
    return b;
  };
  auto predict = [&](const DiffusionBatch& b, int64_t lo, int64_t n) {
    return prior.net->forward(b.xt.narrow(0, lo, n), b.t.narrow(0, lo, n), b.cond.narrow(0, lo, n));
  };
  auto write = [&](std::vector<float> loss) {
    prior.loss = std::move(loss);
    prior.net->to(torch::kCPU);
    h5::Writer w(job.output, provenance(job), job.force);
    write_prior(w, prior);
    w.commit();
  };
  TrainReport rep = run_training(job, *prior.net, int64_t(windows.size()), fingerprint, bytes_per_example(prior.config),
                                 draw, predict, write, device);
  return rep;
}

}  // namespace dnf::diffusion
