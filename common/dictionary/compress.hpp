// svd-compress as a library call (torch-free header; the stage and the tests call it): build
// the SVD dictionary of a trained shape or motion field, fine-tune the shared residual and the
// per-instance coefficients against the instances' samples (supplement sec. 1.1; docs/formats.md, dictionaries) and write the
// dnf.shape-dict / dnf.motion-dict file with the features for diffusion.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/dictionary/evaluate.hpp"
#include "common/nn/options.hpp"

namespace dnf::dictionary {

// The keys of the `shape_dict` and `motion_dict` preset sections (clamp: shape only; loss:
// motion only).
cli::KeyTable compress_keys();

// One `shape_dict` or `motion_dict` preset section (pipelines/presets/*.json), checked against
// compress_keys().
struct CompressSettings {
  int64_t k = 0, r = 0, epochs = 0;
  double lr = 1e-4, lr_factor = 0.5;
  int64_t lr_interval = 0;
  double residual_init_std = 1e-3;  // 0: an exactly zero residual at the start
  int64_t batch_instances = 1, points_per_instance = 1;
  double clamp = 0.1;               // shape: SDF clamp; the loss is divided by it
  std::string loss = "l1";          // motion: "l1" | "mse"
  // Weight of the orthogonality penalty sum_l ||U_l^T R^u_l||^2 + ||V_l^T R^v_l^T||^2 that keeps
  // the residual out of the kept SVD subspace (described in the paper, off in the released run).
  double svd_reg = 0;
  std::string precision = "fp32";   // of the fine-tuning steps: "fp32" | "bf16" | "auto" (nn/field.hpp)
  static CompressSettings from_json(const nlohmann::json& section, const std::string& kind, const std::string& where);
  double lr_scale(int64_t epoch) const;  // lr_factor ^ floor(epoch / lr_interval)
};

struct CompressJob {
  std::string field;                 // dnf.shape-field or dnf.motion-field
  std::vector<std::string> samples;  // dnf.sdf-samples (shape) / dnf.motion-samples (motion)
  std::string output;
  bool force = false;
  uint64_t seed = 1;
  int threads = 0;
  std::string device = "auto";
  CompressSettings settings;
  EvalPath path = EvalPath::kAuto;   // of the training steps
  // "dnf": the method (per-instance coefficients and a shared residual, fine-tuned). The
  // ablation baselines keep the coefficients of the shared field, the same for every instance,
  // and give features of the code alone: "svd" truncates every layer to k components (r = 0,
  // no fine-tuning); "latent" keeps every component, so the network is the code-only field.
  std::string variant = "dnf";
  // New instances against a trained dictionary (make animate): the shared parts (U, V^T, bias,
  // residual; k, r; variant) come from this dnf.*-dict and stay frozen; only the coefficients of
  // the field's instances are fine-tuned, starting at the dictionary's mean coefficients. The
  // field is then a codes-only fit (fit-shape --codes-only) of the same network.
  std::string dictionary;
  nlohmann::json config;             // the output's `config` attribute
  std::string command;
  nn::CheckpointOptions checkpoint;
  nn::ScaleOptions scale;            // micro-batches and ranks
  std::function<void(int64_t step)> on_step;  // after every optimiser step (tests)
};

struct CompressReport {
  std::string kind;
  int64_t instances = 0;   // shape: sequences; motion: sequences x frames
  int64_t feature_dim = 0;
  std::vector<int64_t> token_lengths;
  std::vector<double> energy;  // per layer, fraction of sum(s^2) kept
  std::string metric;          // "sdf_l1" or "position_l1"
  double error_field = 0, error_before = 0, error_after = 0;  // mean over instances
  int64_t epochs = 0, steps = 0;
  double seconds = 0, steps_per_second = 0, points_per_second = 0;
  nlohmann::json quality;      // as stored in the output's `quality` attribute
};

// The `network` kind ("shape" | "motion") of a field file; InputError when it is not a field.
std::string field_kind(const std::string& path);

CompressReport svd_compress(const CompressJob& job);

// The rows of one instance's N samples that the error measurements evaluate, one of `instances`
// instances: all of them while the instances hold about 2^20 samples or fewer, else the
// instance's share (at least 4,096) evenly spaced through its samples' order.
std::vector<int64_t> measured_rows(int64_t N, size_t instances);

// The report as JSON (what --report writes).
nlohmann::json report_json(const CompressReport& r);

}  // namespace dnf::dictionary
