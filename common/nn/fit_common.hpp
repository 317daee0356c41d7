// Internals shared by fit_shape.cpp and fit_motion.cpp: the auto-decoder training driver
// (schedule, Adam groups, checkpoints, progress, output) and small sampling helpers.
#pragma once
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/io/h5.hpp"
#include "common/nn/field.hpp"
#include "common/nn/fit.hpp"

namespace dnf::nn::detail {

// N(0, std^2) values from a generator derived from `seed` and `salt`.
torch::Tensor random_normal(const std::vector<int64_t>& shape, double std, uint64_t seed, uint64_t salt);
// A random permutation of 0..n-1 (Fisher-Yates with our generator).
std::vector<int64_t> permutation(int64_t n, std::mt19937_64& rng);
// p indices of 0..n-1: without replacement when p <= n, else with replacement. (p) int64.
torch::Tensor draw_indices(int64_t n, int64_t p, std::mt19937_64& rng);
void check_finite(const std::vector<float>& v, const std::string& where);
// The `name` attribute of a samples file, else the file name without folder and extension.
std::string sequence_name(const h5::Reader& r);
void check_unique_names(const std::vector<std::string>& names, const std::vector<std::string>& paths);

struct TrainSpec {
  const FitJob* job = nullptr;
  Field* field = nullptr;           // net and codes (on the device); names set; written at the end
  std::string format;               // output format
  int64_t instances = 0;            // number of sequences
  int64_t evals_per_sequence = 0;   // point evaluations per sequence per step (for points/s)
  // One step's loss for the sequences `seqs` (on the device); may draw from rng.
  std::function<torch::Tensor(const torch::Tensor& seqs, int64_t epoch, std::mt19937_64& rng)> loss;
};

FitReport train(const TrainSpec& spec, torch::Device device);

}  // namespace dnf::nn::detail
