// Token layouts, model configurations and their parameter counts.
#include "common/diffusion/model_config.hpp"

#include <stdexcept>

namespace dnf::diffusion {

TokenLayout layout_from_json(const nlohmann::json& j0) {
  const nlohmann::json j = j0.is_string() ? nlohmann::json::parse(j0.get<std::string>()) : j0;
  if (!j.is_array() || j.empty()) throw std::invalid_argument("token_layout must be a non-empty JSON list");
  TokenLayout l;
  for (const auto& p : j) {
    if (!p.is_object() || !p.contains("name") || !p.contains("length") || !p["length"].is_number_integer())
      throw std::invalid_argument("token_layout entries must be {\"name\": ..., \"length\": N}");
    TokenPiece t{p["name"].get<std::string>(), p["length"].get<int64_t>()};
    if (t.length < 1) throw std::invalid_argument("token_layout piece '" + t.name + "' has length < 1");
    l.push_back(t);
  }
  return l;
}

nlohmann::json layout_to_json(const TokenLayout& l) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& p : l) j.push_back({{"name", p.name}, {"length", p.length}});
  return j;
}

int64_t layout_size(const TokenLayout& l) {
  int64_t n = 0;
  for (const auto& p : l) n += p.length;
  return n;
}

bool same_layout(const TokenLayout& a, const TokenLayout& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].name != b[i].name || a[i].length != b[i].length) return false;
  return true;
}

static void check_sizes(int64_t width, int64_t blocks, int64_t heads) {
  if (width < 1 || blocks < 0 || heads < 1 || width % heads != 0)
    throw std::invalid_argument("model width must be a positive multiple of heads and blocks >= 0");
}

nlohmann::json ShapeModelConfig::to_json() const {
  return {{"kind", "shape"}, {"token_layout", layout_to_json(layout)}, {"width", width}, {"blocks", blocks},
          {"heads", heads}, {"time_frequencies", kTimeFrequencies}};
}

ShapeModelConfig ShapeModelConfig::from_json(const nlohmann::json& j) {
  ShapeModelConfig c;
  c.layout = layout_from_json(j.at("token_layout"));
  c.width = j.at("width").get<int64_t>();
  c.blocks = j.at("blocks").get<int64_t>();
  c.heads = j.at("heads").get<int64_t>();
  check_sizes(c.width, c.blocks, c.heads);
  return c;
}

int64_t MotionModelConfig::condition_dim() const {
  return condition == "latent" ? shape_layout.at(0).length : layout_size(shape_layout);
}

nlohmann::json MotionModelConfig::to_json() const {
  return {{"kind", "motion"}, {"token_layout", layout_to_json(layout)},
          {"shape_token_layout", layout_to_json(shape_layout)}, {"window", window}, {"width", width},
          {"blocks", blocks}, {"heads", heads}, {"condition", condition}, {"clean_context", clean_context},
          {"time_frequencies", kTimeFrequencies}};
}

MotionModelConfig MotionModelConfig::from_json(const nlohmann::json& j) {
  MotionModelConfig c;
  c.layout = layout_from_json(j.at("token_layout"));
  c.shape_layout = layout_from_json(j.at("shape_token_layout"));
  c.window = j.at("window").get<int64_t>();
  c.width = j.at("width").get<int64_t>();
  c.blocks = j.at("blocks").get<int64_t>();
  c.heads = j.at("heads").get<int64_t>();
  c.condition = j.at("condition").get<std::string>();
  c.clean_context = j.value("clean_context", false);
  check_sizes(c.width, c.blocks, c.heads);
  if (c.window < 1) throw std::invalid_argument("window must be >= 1");
  if (c.condition != "tokens" && c.condition != "latent")
    throw std::invalid_argument("condition must be 'tokens' or 'latent', not '" + c.condition + "'");
  return c;
}

namespace {
// Attention with q/k/v/out projections (with bias); keys and values from kv_dim inputs.
int64_t attention(int64_t w, int64_t kv) { return (w * w + w) + 2 * (kv * w + w) + (w * w + w); }
int64_t layer_norm(int64_t w) { return 2 * w; }
int64_t mlp(int64_t w) { return (w * 4 * w + 4 * w) + (4 * w * w + w); }
// Bias-free projections of every piece (plus the timestep token) and per-piece heads with bias.
int64_t projections(const TokenLayout& l, int64_t w, bool with_time) {
  return (layout_size(l) + (with_time ? kTimeTokenSize : 0)) * w;
}
int64_t heads(const TokenLayout& l, int64_t w) { return layout_size(l) * w + layout_size(l); }
}  // namespace

int64_t count_parameters(const ShapeModelConfig& c) {
  const int64_t w = c.width, n = int64_t(c.layout.size()) + 1;
  const int64_t block = layer_norm(w) + attention(w, w) + layer_norm(w) + mlp(w);
  return projections(c.layout, w, true) + layer_norm(w) + n * w + c.blocks * block + layer_norm(w) + heads(c.layout, w);
}

int64_t count_parameters(const MotionModelConfig& c) {
  const int64_t w = c.width, n = int64_t(c.layout.size()) + 1;
  const bool tokens = c.condition == "tokens";
  const int64_t kv = tokens ? w : c.condition_dim();
  const int64_t block = 3 * (layer_norm(w) + attention(w, w)) - attention(w, w) + attention(w, kv) +
                        layer_norm(w) + mlp(w);
  int64_t cond = 0;
  if (tokens) cond = projections(c.shape_layout, w, false) + layer_norm(w) + int64_t(c.shape_layout.size()) * w;
  return projections(c.layout, w, true) + layer_norm(w) + n * w + c.window * layout_size(c.layout) + cond + c.blocks * block +
         layer_norm(w) + heads(c.layout, w);
}

}  // namespace dnf::diffusion
