// Configurations of the two diffusion transformers (torch-free, so stage mains and file
// readers can use them). Stored as the `model` attribute of prior files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::diffusion {

// One piece of a feature vector = one token (`token_layout` of the features files).
struct TokenPiece {
  std::string name;
  int64_t length = 0;
};
using TokenLayout = std::vector<TokenPiece>;

// Parses [{"name":..., "length":...}, ...]; throws std::invalid_argument when malformed.
TokenLayout layout_from_json(const nlohmann::json& j);
nlohmann::json layout_to_json(const TokenLayout& l);
int64_t layout_size(const TokenLayout& l);
bool same_layout(const TokenLayout& a, const TokenLayout& b);

// Timestep token: [sin(w_i t) (128), cos(w_i t) (128), t], w_i = 2^linspace(0, 20, 128).
constexpr int64_t kTimeFrequencies = 128;
constexpr int64_t kTimeTokenSize = 2 * kTimeFrequencies + 1;

struct ShapeModelConfig {
  TokenLayout layout;
  int64_t width = 128, blocks = 4, heads = 4;
  nlohmann::json to_json() const;
  static ShapeModelConfig from_json(const nlohmann::json& j);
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
  static MotionModelConfig from_json(const nlohmann::json& j);
};

// Parameter counts computed from the configuration (the same formula the modules realise;
// tests check both agree at small sizes).
int64_t count_parameters(const ShapeModelConfig& c);
int64_t count_parameters(const MotionModelConfig& c);

}  // namespace dnf::diffusion
