// The token layout of a dictionary feature: the pieces [code | layer0 | layer1 | ...] in order,
// one token each for the diffusion transformers. Stored as the `token_layout` attribute of
// dictionaries, priors and generated files (docs/formats.md). Torch-free.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/formats/field_config.hpp"

namespace dnf::formats {

struct TokenPiece {
  std::string name;    // "code", "layer0", ...
  int64_t length = 0;
  int64_t offset = 0;  // start within the feature vector
};
using TokenLayout = std::vector<TokenPiece>;

// [code (feature_code_dim) | layer l: k_l + r values for l = 0..depth].
TokenLayout token_layout(const FieldConfig& c, int64_t k, int64_t r);
// [code] alone: the features of dictionaries whose coefficients are shared by every instance.
TokenLayout code_layout(const FieldConfig& c);
nlohmann::json layout_to_json(const TokenLayout& l);  // [{"name", "length"}, ...]
// Parses the attribute (object list or its JSON text; offsets recomputed); InputError naming
// `where` when malformed.
TokenLayout layout_from_json(const nlohmann::json& j, const std::string& where);
int64_t layout_size(const TokenLayout& l);
bool same_layout(const TokenLayout& a, const TokenLayout& b);
std::string layout_text(const TokenLayout& l);  // compact JSON, for messages

}  // namespace dnf::formats
