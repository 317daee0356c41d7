// Gaussian diffusion (supplement sec. 1.2-1.3): the linear beta schedule, forward noising q(x_t | x_0), the
// x0-prediction loss, and the strided step subsets DDIM walks.
#pragma once
#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace dnf::diffusion {

// Steps are indexed t = 0..T-1; step t has noise level alpha_bar[t] = prod_{s<=t} (1 - beta_s).
// "Step -1" is the clean signal (alpha_bar = 1).
struct Schedule {
  int64_t steps = 0;
  std::vector<double> beta, alpha, alpha_bar;

  static Schedule linear(int64_t steps, double beta_start, double beta_end);
  double abar(int64_t t) const { return t < 0 ? 1.0 : alpha_bar.at(t); }

  // x_t = sqrt(abar_t) x0 + sqrt(1 - abar_t) noise, with one t per batch row.
  // x0, noise: (B, ...); t: (B) int64 (t = -1 leaves the row clean).
  torch::Tensor q_sample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const;
  // The same at one step for the whole tensor.
  torch::Tensor q_sample(const torch::Tensor& x0, int64_t t, const torch::Tensor& noise) const;

  // `count` steps out of T, descending, from T-1 down to 0 (evenly spaced, rounded, distinct).
  // count >= T gives every step.
  std::vector<int64_t> strided(int64_t count) const;
};

// MSE between the predicted and the true x0 (mean over every element).
torch::Tensor x0_loss(const torch::Tensor& predicted_x0, const torch::Tensor& x0);

// A torch CPU generator for tensor noise, seeded from our own family (common/io/random.hpp).
torch::Generator make_generator(uint64_t seed);

}  // namespace dnf::diffusion
