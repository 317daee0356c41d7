// dnf.shape-prior / dnf.motion-prior files: a trained diffusion transformer with its
// configuration, diffusion schedule, optional feature standardisation and loss curve.
#pragma once
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/diffusion/schedule.hpp"
#include "common/diffusion/transformer.hpp"
#include "common/io/h5.hpp"

namespace dnf::diffusion {

// Per-dimension standardisation z = (x - mean) / std; off = identity.
struct Standardizer {
  torch::Tensor mean, std;  // (D) or undefined when off
  bool on() const { return mean.defined(); }
  // Statistics over every row of `x` (..., D); std floored at 1e-5.
  static Standardizer fit(const torch::Tensor& x);
  torch::Tensor apply(const torch::Tensor& x) const;
  torch::Tensor invert(const torch::Tensor& z) const;
  Standardizer to(const torch::Device& d) const;
};

struct DiffusionConfig {
  int64_t timesteps = 500;
  double beta_start = 1e-4, beta_end = 0.02;
  Schedule schedule() const { return Schedule::linear(timesteps, beta_start, beta_end); }
  nlohmann::json to_json() const;
  static DiffusionConfig from_json(const nlohmann::json& j);
};

struct ShapePrior {
  ShapeModelConfig config;
  DiffusionConfig diffusion;
  ShapeTransformer net{nullptr};
  Standardizer stats;
  std::vector<float> loss;
};

struct MotionPrior {
  MotionModelConfig config;
  DiffusionConfig diffusion;
  MotionTransformer net{nullptr};
  Standardizer stats;            // of the motion features (Dm)
  Standardizer condition_stats;  // of the condition vectors (condition_dim)
  std::vector<float> loss;
};

void write_prior(h5::Writer& w, const ShapePrior& p);
void write_prior(h5::Writer& w, const MotionPrior& p);
// Throws InputError naming the file on a wrong format, config or parameter shape.
ShapePrior read_shape_prior(const std::string& path);
MotionPrior read_motion_prior(const std::string& path);

}  // namespace dnf::diffusion
