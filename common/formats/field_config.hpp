// The structure of a neural field MLP (shape or motion): the one description every module uses
// (fit-shape/fit-motion build it, svd-compress factorises it, extract evaluates it). Torch-free;
// stored as the `network` root attribute of field and dictionary files (docs/formats.md).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::formats {

struct LayerShape {
  int64_t out = 0, in = 0;
};

struct FieldConfig {
  std::string kind = "shape";      // "shape" | "motion"
  std::vector<int64_t> code_dims;  // [Ls] (shape) or [Ls, Lm] (motion): codes before the encoding
  int64_t frequencies = 8;         // F: the encoding has 3 + 6F values
  int64_t width = 512;             // hidden width W
  int64_t depth = 8;               // hidden layers; depth + 1 linear layers in all
  int64_t skip_layer = 4;          // layer whose input is [h, input]; no skip unless 0 < skip < depth
  int64_t output_dim = 1;          // 1 (SDF) or 3 (offset)
  std::string output = "tanh";     // "tanh" | "offset" (identity; the position is x + output)
  bool weight_norm = true;         // on the hidden layers

  int64_t code_dim() const;  // sum of code_dims
  // Length of one instance's code in a dictionary feature: Ls (shape) or Lm (motion).
  int64_t feature_code_dim() const { return code_dims.empty() ? 0 : code_dims.back(); }
  int64_t encoding_dim() const { return 3 + 6 * frequencies; }
  int64_t input_dim() const { return code_dim() + encoding_dim(); }
  int64_t num_layers() const { return depth + 1; }
  bool has_skip() const { return skip_layer > 0 && skip_layer < depth; }
  // Sizes of linear layer l (0..depth): layer skip_layer-1 outputs width - input_dim, layer
  // skip_layer takes [h, input] (width values), the last outputs output_dim.
  int64_t layer_in(int64_t l) const;
  int64_t layer_out(int64_t l) const;
  std::vector<LayerShape> layer_shapes() const;
  // Components a dictionary keeps per layer: k_l = min(k, out, in).
  std::vector<int64_t> kept_ranks(int64_t k) const;

  // Throws InputError naming `where` when the values do not make a network.
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
  // Accepts the object or its JSON text; InputError naming `where` on a missing or mistyped key.
  static FieldConfig from_json(const nlohmann::json& j, const std::string& where);
};

// Bounds every reader enforces, so a damaged attribute cannot ask for absurd allocations.
inline constexpr int64_t kMaxFieldWidth = 65536, kMaxFieldDepth = 256, kMaxCodeDim = 65536, kMaxFrequencies = 30;

}  // namespace dnf::formats
