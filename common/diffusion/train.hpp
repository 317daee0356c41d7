// train-shape, train-motion and sample as library calls (torch-free header for the stage
// mains and the tests): training the diffusion transformers and sampling (supplement sec. 1.2-1.3).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/nn/options.hpp"

namespace dnf::diffusion {

// The keys of the `shape_diffusion` (motion false) or `motion_diffusion` section, and of `sample`.
cli::KeyTable diffusion_keys(bool motion);
cli::KeyTable sample_keys();

// A `shape_diffusion` or `motion_diffusion` preset section, checked against diffusion_keys().
struct TrainSettings {
  int64_t width = 128, blocks = 4, heads = 4, timesteps = 500;
  double beta_start = 1e-4, beta_end = 0.02;
  int64_t epochs = 100, batch = 16;
  double lr = 1e-4, weight_decay = 0.01, lr_decay = 0.9;
  int64_t lr_decay_every = 50;
  bool standardize = false;
  bool decay_all = false;  // weight decay on every parameter (the released run), else linear weights only
  std::string precision = "fp32";  // the transformer's matrix products: fp32 | bf16 | auto (nn::compute_type_for)
  std::string init = "default";    // "normal": reference_init (N(0, 0.02^2)); "default": libtorch's
  // motion only
  int64_t window = 6;
  std::string condition = "tokens";
  bool reverse = true;
  int64_t jitter_max_step = 0;
  // Fraction of training windows whose first c frames (c uniform in [1, W-1]) are given clean, at
  // step 0, and left out of the loss: the model learns to continue a clean context, which
  // out-painting then uses (ContextMode::clean). 0 = the reference (no such windows).
  double context_training = 0;
  static TrainSettings from_json(const nlohmann::json& section, bool motion, const std::string& where);
  double lr_at(int64_t epoch) const;  // lr * lr_decay ^ floor(epoch / lr_decay_every)
};

struct TrainJob {
  std::string input;        // dnf.shape-dict (train-shape) or dnf.motion-dict (train-motion)
  std::string shape_input;  // train-motion: the dnf.shape-dict of the same sequences (the condition)
  std::string output;
  bool force = false;
  uint64_t seed = 1;
  int threads = 0;
  std::string device = "auto";
  TrainSettings settings;
  nlohmann::json config;    // stored as `config`
  std::string command;
  nn::CheckpointOptions checkpoint;
  nn::ScaleOptions scale;   // micro-batches and ranks
  std::function<void(int64_t step)> on_step;  // after every optimiser step (tests)
};

struct TrainReport {
  int64_t epochs = 0, steps = 0, parameters = 0, examples = 0;
  double final_loss = 0, seconds = 0, steps_per_second = 0;
};

TrainReport train_shape_prior(const TrainJob& job);
TrainReport train_motion_prior(const TrainJob& job);

struct SampleJob {
  std::string shape_prior, motion_prior, output;
  int64_t count = 4, frames = 16, steps = 50, context = 2, batch = 64;
  double eta = 0;  // DDIM stochasticity (0: deterministic, the paper; 1: DDPM-like)
  std::string precision = "fp32";  // of the priors' matrix products: fp32 | bf16 | auto
  // How out-painting fills the context slots: "renoise" (supplement sec. 1.3), "clean" (needs a prior trained
  // with --context-training > 0) or "auto" (clean when the prior was trained for it).
  std::string context_mode = "auto";
  std::string shapes;              // a dnf.shape-dict whose features to animate instead of sampling
  std::vector<std::string> names;  // with `shapes`: which of its sequences (empty = all)
  bool force = false;
  uint64_t seed = 1;
  int threads = 0;
  std::string device = "auto";
  nlohmann::json config;
  std::string command;
};

struct SampleReport {
  int64_t count = 0, frames = 0, passes = 0;
  std::string context_mode;  // "renoise" or "clean"
  double seconds = 0;
};

SampleReport sample(const SampleJob& job);

}  // namespace dnf::diffusion
