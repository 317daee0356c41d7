// DDIM (eta = 0, or with fresh noise each step) and sliding-window out-painting.
#include "common/diffusion/ddim.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dnf::diffusion {

namespace {
// The noise a prediction x0 implies at step t, written as (x_t - sqrt(ab) x0) / sqrt(1 - ab): the
// same as the paper's form, better rounded.
torch::Tensor implied_eps(const Schedule& s, const torch::Tensor& x_t, const torch::Tensor& x0, int64_t t) {
  const double ab = s.abar(t);
  return (x_t - std::sqrt(ab) * x0) / std::sqrt(1.0 - ab);
}
}  // namespace

torch::Tensor ddim_step(const Schedule& s, const torch::Tensor& x_t, const torch::Tensor& x0, int64_t t, int64_t t_prev) {
  const double ab_prev = s.abar(t_prev);
  return std::sqrt(ab_prev) * x0 + std::sqrt(1.0 - ab_prev) * implied_eps(s, x_t, x0, t);
}

double ddim_sigma(const Schedule& s, int64_t t, int64_t t_prev, double eta) {
  if (eta <= 0 || t_prev < 0) return 0.0;
  const double ab = s.abar(t), ab_prev = s.abar(t_prev);
  return eta * std::sqrt((1.0 - ab_prev) / (1.0 - ab)) * std::sqrt(std::max(0.0, 1.0 - ab / ab_prev));
}

torch::Tensor ddim_step(const Schedule& s, const torch::Tensor& x_t, const torch::Tensor& x0, int64_t t, int64_t t_prev,
                        double eta, const torch::Tensor& z) {
  const double sigma = ddim_sigma(s, t, t_prev, eta);
  if (sigma == 0.0) return ddim_step(s, x_t, x0, t, t_prev);
  const double ab_prev = s.abar(t_prev);
  return std::sqrt(ab_prev) * x0 + std::sqrt(std::max(0.0, 1.0 - ab_prev - sigma * sigma)) * implied_eps(s, x_t, x0, t) +
         sigma * z;
}

namespace {
// One step of a walk: deterministic, or (sigma > 0) with fresh noise of `item` per batch row
// drawn from gens, on x's device. No noise is drawn for a deterministic step.
torch::Tensor walk_step(const Schedule& s, const torch::Tensor& x, const torch::Tensor& x0, int64_t t, int64_t t_prev,
                        double eta, std::vector<torch::Generator>* gens, const std::vector<int64_t>& item) {
  if (ddim_sigma(s, t, t_prev, eta) == 0.0) return ddim_step(s, x, x0, t, t_prev);
  return ddim_step(s, x, x0, t, t_prev, eta, per_item_noise(*gens, item).to(x.device()));
}

torch::Tensor walk(const Schedule& s, const Denoiser& net, const torch::Tensor& noise, const std::vector<int64_t>& steps,
                   double eta, std::vector<torch::Generator>* gens) {
  if (steps.empty()) throw std::invalid_argument("DDIM needs at least one step");
  torch::NoGradGuard no_grad;
  const std::vector<int64_t> item(noise.sizes().begin() + 1, noise.sizes().end());
  torch::Tensor x = noise;
  for (size_t i = 0; i < steps.size(); ++i) {
    const int64_t t = steps[i];
    const int64_t t_prev = i + 1 < steps.size() ? steps[i + 1] : -1;
    x = walk_step(s, x, net(x, t), t, t_prev, eta, gens, item);
  }
  return x;
}
}  // namespace

torch::Tensor ddim_sample(const Schedule& s, const Denoiser& net, const torch::Tensor& noise,
                          const std::vector<int64_t>& steps, double eta, std::vector<torch::Generator>& gens) {
  return walk(s, net, noise, steps, eta, &gens);
}

torch::Tensor ddim_sample(const Schedule& s, const Denoiser& net, const torch::Tensor& noise,
                          const std::vector<int64_t>& steps) {
  return walk(s, net, noise, steps, 0.0, nullptr);
}

torch::Tensor per_item_noise(std::vector<torch::Generator>& gens, const std::vector<int64_t>& item_shape) {
  std::vector<torch::Tensor> parts;
  parts.reserve(gens.size());
  for (auto& g : gens) parts.push_back(torch::randn(item_shape, g, torch::kFloat));
  return torch::stack(parts);
}

const char* context_mode_name(ContextMode m) { return m == ContextMode::clean ? "clean" : "renoise"; }

torch::Tensor outpaint_sample(const Schedule& s, const WindowDenoiser& net, int64_t window, int64_t dim,
                              int64_t frames, int64_t context, const std::vector<int64_t>& steps,
                              std::vector<torch::Generator>& gens, ContextMode mode, const OutpaintTrace* trace,
                              double eta) {
  // One step; with eta > 0 fresh noise for the whole window from gens (not on the last step).
  auto step = [&](const torch::Tensor& x, const torch::Tensor& x0, int64_t t, int64_t t_prev) {
    return walk_step(s, x, x0, t, t_prev, eta, &gens, {x.size(1), dim});
  };
  if (frames < 1) throw std::invalid_argument("at least one frame is needed");
  if (frames > window && (context < 0 || context >= window))
    throw std::invalid_argument("the out-painting context must be in [0, window)");
  if (steps.empty()) throw std::invalid_argument("DDIM needs at least one step");
  torch::NoGradGuard no_grad;
  // Pass 0: a whole window.
  torch::Tensor x = per_item_noise(gens, {window, dim});
  for (size_t i = 0; i < steps.size(); ++i) {
    const int64_t t = steps[i], t_prev = i + 1 < steps.size() ? steps[i + 1] : -1;
    if (trace && trace->on_step) trace->on_step(0, t, x);
    x = step(x, net(x, t, 0), t, t_prev);
  }
  std::vector<torch::Tensor> out{x.slice(1, 0, std::min(window, frames))};
  int64_t have = std::min(window, frames);
  const int64_t clean = mode == ContextMode::clean ? context : 0;
  for (int pass = 1; have < frames; ++pass) {
    const torch::Tensor all = torch::cat(out, 1);
    const torch::Tensor ctx = all.slice(1, have - context, have);  // (B, c, D), clean
    if (trace && trace->on_pass) trace->on_pass(pass, have, ctx);
    const int64_t fresh = window - context;
    torch::Tensor w = torch::cat({ctx, per_item_noise(gens, {fresh, dim})}, 1);
    for (size_t i = 0; i < steps.size(); ++i) {
      const int64_t t = steps[i], t_prev = i + 1 < steps.size() ? steps[i + 1] : -1;
      // renoise: the context noised to this step, with fresh noise every step; clean: as it is.
      const torch::Tensor ctx_t = clean ? ctx : s.q_sample(ctx, t, per_item_noise(gens, {context, dim}));
      w = torch::cat({ctx_t, w.slice(1, context, window)}, 1);
      if (trace && trace->on_step) trace->on_step(pass, t, w);
      w = step(w, net(w, t, clean), t, t_prev);
    }
    const int64_t keep = std::min(fresh, frames - have);
    out.push_back(w.slice(1, context, context + keep));
    have += keep;
  }
  return torch::cat(out, 1);
}

torch::Tensor outpaint_sample(const Schedule& s, const Denoiser& net, int64_t window, int64_t dim,
                              int64_t frames, int64_t context, const std::vector<int64_t>& steps,
                              std::vector<torch::Generator>& gens, const OutpaintTrace* trace) {
  const WindowDenoiser wnet = [&](const torch::Tensor& x, int64_t t, int64_t) { return net(x, t); };
  return outpaint_sample(s, wnet, window, dim, frames, context, steps, gens, ContextMode::renoise, trace);
}

}  // namespace dnf::diffusion
