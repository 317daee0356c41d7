// DDIM sampling (deterministic, eta = 0, as supplement sec. 1.3; or with eta > 0 fresh noise each step) over any descending subset of the diffusion
// steps, and the sliding-window out-painting that makes motion windows longer than the model's.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <torch/torch.h>

#include "common/diffusion/schedule.hpp"

namespace dnf::diffusion {

// The network: given x_t (B, ...) at step t (same for the whole batch), returns predicted x0.
using Denoiser = std::function<torch::Tensor(const torch::Tensor& x_t, int64_t t)>;

// One DDIM step from t to t_prev (t_prev = -1: the clean end point) given the prediction x0:
// eps = (x_t / sqrt(abar_t) - x0) / sqrt(1/abar_t - 1); x_prev = sqrt(abar_prev) x0 + sqrt(1 - abar_prev) eps.
torch::Tensor ddim_step(const Schedule& s, const torch::Tensor& x_t, const torch::Tensor& x0, int64_t t, int64_t t_prev);
// The generalised step (DDIM paper eq. 12): sigma = eta sqrt((1 - abar_prev) / (1 - abar_t))
// sqrt(1 - abar_t / abar_prev); x_prev = sqrt(abar_prev) x0 + sqrt(1 - abar_prev - sigma^2) eps + sigma z.
// eta 0 is the step above; eta 1 with every step is DDPM's ancestral sampler. z: fresh N(0, 1)
// noise of x_t's shape (unused when sigma is 0: the last step, or eta 0).
torch::Tensor ddim_step(const Schedule& s, const torch::Tensor& x_t, const torch::Tensor& x0, int64_t t, int64_t t_prev,
                        double eta, const torch::Tensor& z);
// sigma of that step.
double ddim_sigma(const Schedule& s, int64_t t, int64_t t_prev, double eta);

// Walks `steps` (descending, as Schedule::strided) from x_T = `noise` to x0.
torch::Tensor ddim_sample(const Schedule& s, const Denoiser& net, const torch::Tensor& noise,
                          const std::vector<int64_t>& steps);
// With eta > 0: each step's fresh noise from `gens` (one generator per batch row, drawn after the
// starting noise), moved to the noise's device.
torch::Tensor ddim_sample(const Schedule& s, const Denoiser& net, const torch::Tensor& noise,
                          const std::vector<int64_t>& steps, double eta, std::vector<torch::Generator>& gens);

// Draws noise of `item_shape` for each of `count` items from per-item generators, (count, ...).
torch::Tensor per_item_noise(std::vector<torch::Generator>& gens, const std::vector<int64_t>& item_shape);

// Observers for tests and diagnostics of the out-painting (all optional).
struct OutpaintTrace {
  // Once per pass after the first: pass index (1..), first new frame index, the clean context (B, c, D).
  std::function<void(int pass, int64_t start, const torch::Tensor& context)> on_pass;
  // Every denoising step of every pass: the window fed to the network (B, W, D) at step t.
  std::function<void(int pass, int64_t t, const torch::Tensor& window)> on_step;
};

// How the context slots of an out-painting pass are filled before each denoising step.
enum class ContextMode {
  // supplement sec. 1.3 and the reference: the context noised to the current step, fresh noise every step.
  // Even an exact denoiser then continues the context only loosely (the new frames settle on a
  // window the noised context merely allows), so pass boundaries can jump.
  renoise,
  // The clean context, its frames marked as step 0: the network conditions on the real context.
  // Needs a model trained with clean-context windows (train-motion --context-training).
  clean,
};
const char* context_mode_name(ContextMode m);

// A window network told how many leading frames are clean context (0: every frame is at step t).
using WindowDenoiser = std::function<torch::Tensor(const torch::Tensor& x_t, int64_t t, int64_t clean_frames)>;

// Motion sequences of `frames` frames from a window model (W frames per call):
// pass 0 samples a whole window by DDIM; each later pass keeps the last `context` frames,
// starts [context, fresh noise], and at every step fills the context slots (`mode`), denoises
// the whole window one step and keeps the new slots; after the last step the new W - context
// frames are appended (the last pass may keep fewer). net maps (B, W, D) windows; returns
// (B, frames, D). Noise comes from `gens` (one generator per batch row, so an item's result does
// not depend on the batch); the clean mode draws no context noise.
torch::Tensor outpaint_sample(const Schedule& s, const WindowDenoiser& net, int64_t window, int64_t dim,
                              int64_t frames, int64_t context, const std::vector<int64_t>& steps,
                              std::vector<torch::Generator>& gens, ContextMode mode,
                              const OutpaintTrace* trace = nullptr, double eta = 0);
// The paper's procedure (ContextMode::renoise) with a plain denoiser.
torch::Tensor outpaint_sample(const Schedule& s, const Denoiser& net, int64_t window, int64_t dim,
                              int64_t frames, int64_t context, const std::vector<int64_t>& steps,
                              std::vector<torch::Generator>& gens, const OutpaintTrace* trace = nullptr);

}  // namespace dnf::diffusion
