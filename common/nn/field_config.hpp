// The settings of a neural field MLP (shape or motion), torch-free; stored as the `network`
// root attribute of dnf.shape-field / dnf.motion-field files (docs/formats.md).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::nn {

struct FieldConfig {
  std::string kind = "shape";          // "shape" | "motion"
  std::vector<int64_t> code_dims;      // [Ls] (shape) or [Ls, Lm] (motion): codes before the encoding
  int64_t frequencies = 8;             // F: encoding has 3 + 6F values
  int64_t width = 512;                 // hidden width W
  int64_t depth = 8;                   // hidden layers; depth + 1 linear layers in all
  int64_t skip_layer = 4;              // layer whose input is [h, input]; <= 0: no skip
  int64_t output_dim = 1;              // 1 (SDF) or 3 (offset)
  std::string output = "tanh";         // "tanh" | "offset" (identity; the caller adds x)
  bool weight_norm = true;             // on the hidden layers

  int64_t code_dim() const;            // sum of code_dims
  int64_t encoding_dim() const { return 3 + 6 * frequencies; }
  int64_t input_dim() const { return code_dim() + encoding_dim(); }
  int64_t num_layers() const { return depth + 1; }
  bool has_skip() const { return skip_layer > 0 && skip_layer < depth; }
  // Sizes of linear layer l (0..depth).
  int64_t layer_in(int64_t l) const;
  int64_t layer_out(int64_t l) const;

  // Throws InputError(where) when the sizes do not make a network (e.g. width <= input_dim
  // with a skip).
  void validate(const std::string& where) const;
  nlohmann::json to_json() const;
  static FieldConfig from_json(const nlohmann::json& j, const std::string& where);
};

}  // namespace dnf::nn
