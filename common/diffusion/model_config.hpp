// Configurations of the two diffusion transformers (torch-free, so stage mains and file
// readers can use them). Stored as the `model` attribute of prior files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/formats/token_layout.hpp"

namespace dnf::diffusion {

// One piece of a feature vector = one token (formats/token_layout.hpp).
using formats::layout_size;
using formats::layout_to_json;
using formats::same_layout;
using formats::TokenLayout;
using formats::TokenPiece;

// Timestep token: [sin(w_i t) (128), cos(w_i t) (128), t], w_i = 2^linspace(0, 20, 128).
constexpr int64_t kTimeFrequencies = 128;
constexpr int64_t kTimeTokenSize = 2 * kTimeFrequencies + 1;

struct ShapeModelConfig {
  TokenLayout layout;
  int64_t width = 128, blocks = 4, heads = 4;
  nlohmann::json to_json() const;
  // InputError naming `where` when a key is missing or a value out of range.
  static ShapeModelConfig from_json(const nlohmann::json& j, const std::string& where);
};

// condition: "tokens" (cross-attend to the projected tokens of the whole shape feature) or
// "latent" (the reference: one key/value, the shape code = the first piece of shape_layout).
struct MotionModelConfig {
  TokenLayout layout;        // per-frame motion feature
  TokenLayout shape_layout;  // the conditioning shape feature
  int64_t window = 6, width = 128, blocks = 3, heads = 4;
  std::string condition = "tokens";
  // Trained with clean-context windows too (train-motion --context-training > 0), so sample can
  // give it the clean out-painting context (ContextMode::clean).
  bool clean_context = false;
  int64_t condition_dim() const;  // size of the condition vector the model takes
  nlohmann::json to_json() const;
  static MotionModelConfig from_json(const nlohmann::json& j, const std::string& where);
};

// Parameter counts computed from the configuration (the same formula the modules realise;
// tests check both agree at small sizes).
int64_t count_parameters(const ShapeModelConfig& c);
int64_t count_parameters(const MotionModelConfig& c);

// Bytes one training example keeps alive for backward (activations of every block: LayerNorm
// outputs, q/k/v, attention probabilities, MLP hidden), the estimate the micro-batch plan uses.
double bytes_per_example(const ShapeModelConfig& c);
double bytes_per_example(const MotionModelConfig& c);

}  // namespace dnf::diffusion
