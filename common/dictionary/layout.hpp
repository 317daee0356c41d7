// The field network's structure as recorded in a field or dictionary file (`network` attribute),
// the per-layer shapes it implies and the token layout of the dictionary features. Torch-free.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::dictionary {

// The `network` attribute of dnf.shape-field / dnf.motion-field (docs/formats.md).
struct FieldConfig {
  std::string kind;                // "shape" or "motion"
  std::vector<int64_t> code_dims;  // [Ls] (shape) or [Ls, Lm] (motion)
  int64_t frequencies = 8;
  int64_t width = 512;
  int64_t depth = 8;               // hidden layers; depth + 1 linear layers
  int64_t skip_layer = 4;          // its input is [h, network input]; no skip unless 0 < skip < depth
  int64_t output_dim = 1;
  std::string output = "tanh";     // "tanh" (shape) or "offset" (motion: x + output)
  bool weight_norm = true;

  // Throws InputError naming `where` when a key is missing or the sizes do not fit together.
  static FieldConfig from_json(const nlohmann::json& j, const std::string& where);
  nlohmann::json to_json() const;

  int64_t encoding_dim() const { return 3 + 6 * frequencies; }
  int64_t code_total() const;  // sum of code_dims
  int64_t input_dim() const { return code_total() + encoding_dim(); }
  int64_t num_layers() const { return depth + 1; }
  bool has_skip() const { return skip_layer > 0 && skip_layer < depth; }
  // Code length of one instance's feature: Ls for shape, Lm (the per-frame code) for motion.
  int64_t feature_code_dim() const { return code_dims.back(); }
};

struct LayerShape {
  int64_t out = 0, in = 0;
};

// (out, in) of every linear layer l = 0..depth: layer skip_layer-1 outputs width - input_dim,
// layer skip_layer takes [h, input] (width values), the last outputs output_dim.
std::vector<LayerShape> layer_shapes(const FieldConfig& c);

// Components kept per layer: k_l = min(k, out, in).
std::vector<int64_t> kept_ranks(const FieldConfig& c, int64_t k);

struct TokenPiece {
  std::string name;  // "code", "layer0", ...
  int64_t length = 0;
  int64_t offset = 0;  // start within the feature vector
};

// The feature of one instance: [code | sigma_0, rho_0 | sigma_1, rho_1 | ...];
// piece l has length k_l + r.
std::vector<TokenPiece> token_layout(const FieldConfig& c, int64_t k, int64_t r);
nlohmann::json token_layout_json(const std::vector<TokenPiece>& layout);  // [{"name","length"}, ...]
// Parses a `token_layout` attribute (offsets recomputed); throws InputError naming `where`.
std::vector<TokenPiece> token_layout_from_json(const nlohmann::json& j, const std::string& where);
int64_t feature_dim(const std::vector<TokenPiece>& layout);

}  // namespace dnf::dictionary
