// Token layouts, model configurations and their parameter counts.
#include "common/diffusion/model_config.hpp"

#include "common/formats/json_attr.hpp"
#include "common/io/error.hpp"

namespace dnf::diffusion {

namespace {
void check_sizes(int64_t width, int64_t blocks, int64_t heads, const std::string& where) {
  if (width < 1 || width > 65536 || blocks < 0 || blocks > 1024 || heads < 1 || width % heads != 0)
    throw InputError("model width must be a positive multiple of heads (at most 65536), blocks in [0, 1024]", where);
}
}  // namespace

nlohmann::json ShapeModelConfig::to_json() const {
  return {{"kind", "shape"}, {"token_layout", layout_to_json(layout)}, {"width", width}, {"blocks", blocks},
          {"heads", heads}, {"time_frequencies", kTimeFrequencies}};
}

ShapeModelConfig ShapeModelConfig::from_json(const nlohmann::json& j, const std::string& where) {
  using formats::json_get;
  ShapeModelConfig c;
  if (!j.contains("token_layout")) throw InputError("model has no token_layout", where);
  c.layout = formats::layout_from_json(j["token_layout"], where);
  c.width = json_get<int64_t>(j, "width", where);
  c.blocks = json_get<int64_t>(j, "blocks", where);
  c.heads = json_get<int64_t>(j, "heads", where);
  check_sizes(c.width, c.blocks, c.heads, where);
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

MotionModelConfig MotionModelConfig::from_json(const nlohmann::json& j, const std::string& where) {
  using formats::json_get;
  MotionModelConfig c;
  if (!j.contains("token_layout") || !j.contains("shape_token_layout"))
    throw InputError("model has no token_layout or shape_token_layout", where);
  c.layout = formats::layout_from_json(j["token_layout"], where);
  c.shape_layout = formats::layout_from_json(j["shape_token_layout"], where);
  c.window = json_get<int64_t>(j, "window", where);
  c.width = json_get<int64_t>(j, "width", where);
  c.blocks = json_get<int64_t>(j, "blocks", where);
  c.heads = json_get<int64_t>(j, "heads", where);
  c.condition = json_get<std::string>(j, "condition", where);
  c.clean_context = j.contains("clean_context") ? json_get<bool>(j, "clean_context", where) : false;
  check_sizes(c.width, c.blocks, c.heads, where);
  if (c.window < 1 || c.window > 1024) throw InputError("window must be in [1, 1024]", where);
  if (c.condition != "tokens" && c.condition != "latent")
    throw InputError("condition must be 'tokens' or 'latent', not '" + c.condition + "'", where);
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

double bytes_per_example(const ShapeModelConfig& c) {
  const double n = double(c.layout.size()) + 1, w = double(c.width), h = double(c.heads);
  const double per_block = 16 * n * w + 2 * h * n * n;
  return 4.0 * (double(c.blocks) * per_block + 4 * n * w + 2.0 * double(layout_size(c.layout)));
}

double bytes_per_example(const MotionModelConfig& c) {
  const double p = double(c.layout.size()) + 1, W = double(c.window), n = W * p, w = double(c.width),
               h = double(c.heads);
  const double m = c.condition == "tokens" ? double(c.shape_layout.size()) : 1.0;
  const double per_block = 28 * n * w + 2 * h * (W * p * p + p * W * W + n * m);
  return 4.0 * (double(c.blocks) * per_block + 4.0 * W * double(layout_size(c.layout)) + 4 * n * w);
}

}  // namespace dnf::diffusion
