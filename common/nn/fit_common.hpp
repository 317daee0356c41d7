// Internals shared by fit_shape.cpp and fit_motion.cpp: the auto-decoder training driver
// (schedule, Adam groups, checkpoints, progress, output) and small sampling helpers.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/io/h5.hpp"
#include "common/io/random.hpp"
#include "common/nn/field.hpp"
#include "common/nn/fit.hpp"
#include "common/nn/microbatch.hpp"

namespace dnf::nn::detail {

// N(0, std^2) values from a generator derived from `seed` and `salt`.
torch::Tensor random_normal(const std::vector<int64_t>& shape, double std, uint64_t seed, uint64_t salt);
// p indices of 0..n-1: without replacement when p <= n, else with replacement. (p) int64.
torch::Tensor draw_indices(int64_t n, int64_t p, Rng& rng);
void check_unique_names(const std::vector<std::string>& names, const std::vector<std::string>& paths);

// One step's samples of the batch's sequences, drawn on every rank from the same generator.
struct FitBatch {
  torch::Tensor seqs;  // (B) rows of the codes
  torch::Tensor x;     // (B, P, 3): points (shape) or frame-0 points (motion)
  torch::Tensor y;     // (B, T, P, D): targets per frame (shape: T = 1, D = 1 signed distances)
};

struct TrainSpec {
  const FitJob* job = nullptr;
  Field* field = nullptr;           // net and codes (on the device); names set; written at the end
  std::string format;               // output format
  int64_t instances = 0;            // number of sequences
  int64_t frames = 1;               // T of the batch (motion: frames; shape: 1)
  // Draws the batch of sequences `seqs` (on the device) from rng.
  std::function<FitBatch(const torch::Tensor& seqs, Rng& rng)> draw;
  // The loss of one chunk of the batch, scaled so the chunks of a batch sum to its loss.
  std::function<torch::Tensor(const FitBatch& b, const Chunk& c, int64_t epoch)> chunk_loss;
};

// Activation bytes one point evaluation of the field keeps alive for backward (an estimate for
// the micro-batch plan: every layer's input and output, ReLU masks, gradients in flight).
double field_bytes_per_row(const FieldConfig& c, torch::ScalarType compute);

FitReport train(const TrainSpec& spec, torch::Device device);

}  // namespace dnf::nn::detail
