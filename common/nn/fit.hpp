// fit-shape and fit-motion as library calls (torch-free header; the stages and the tests call
// these): auto-decoder training of a shape or motion field and its codes (docs/stages.md, fit-shape and fit-motion), or
// of new codes against a frozen field (codes_only).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/settings.hpp"
#include "common/nn/options.hpp"

namespace dnf::nn {

// The keys of a `shape_field` or `motion_field` preset section (kind "shape" | "motion").
cli::KeyTable field_keys(const std::string& kind);

// One `shape_field` or `motion_field` preset section (pipelines/presets/*.json), already checked
// against field_keys().
struct FitSettings {
  int64_t code_dim = 0, width = 0, depth = 8, skip_layer = 4, frequencies = 0;
  int64_t epochs = 0, batch_sequences = 0, points_per_sequence = 0;
  double lr_decoder = 0, lr_codes = 0, lr_factor = 0.5;
  int64_t lr_interval = 0;
  double clamp = 0.1;          // shape: SDF clamp of the L1 loss
  std::string loss = "l1";     // motion: "l1" | "mse"
  std::string precision = "fp32";  // hidden-layer products: "fp32" | "bf16" | "auto" (see field.hpp)
  double code_reg = 1e-4;      // code regularisation weight ...
  int64_t code_reg_ramp = 100; // ... ramped in linearly over this many epochs
  static FitSettings from_json(const nlohmann::json& section, const std::string& where);
  // Learning-rate multiplier for an epoch: lr_factor ^ floor(epoch / lr_interval).
  double lr_scale(int64_t epoch) const;
  double reg_weight(int64_t epoch) const;  // code_reg * min(1, epoch / code_reg_ramp)
};

struct FitJob {
  std::vector<std::string> inputs;  // dnf.sdf-samples (shape) or dnf.motion-samples (motion)
  std::string output;               // the field file to write
  bool force = false;
  uint64_t seed = 1;
  int threads = 0;
  std::string device = "auto";
  FitSettings settings;
  nlohmann::json config;            // stored as the output's `config` attribute
  std::string command;              // for provenance
  std::string shape_field;          // motion: the dnf.shape-field with the sequences' shape codes
  bool codes_only = false;          // fit only codes against the frozen networks of `field`
  std::string field;                // the trained field for codes_only
  CheckpointOptions checkpoint;
  ScaleOptions scale;               // micro-batches and ranks
  // Called after every optimiser step (before the interrupt check) with the global step count;
  // tests use it to stop a run at a known point.
  std::function<void(int64_t step)> on_step;
};

struct FitReport {
  int64_t epochs = 0, steps = 0;
  double final_loss = 0;
  double seconds = 0;
  double points_per_second = 0;    // point evaluations (points x frames) per second, forward+backward
};

FitReport fit_shape(const FitJob& job);
FitReport fit_motion(const FitJob& job);

}  // namespace dnf::nn
