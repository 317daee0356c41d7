// FieldConfig sizes, validation and JSON (see field_config.hpp).
#include "common/formats/field_config.hpp"

#include <algorithm>

#include "common/formats/json_attr.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

using nlohmann::json;

int64_t FieldConfig::code_dim() const {
  int64_t s = 0;
  for (int64_t d : code_dims) s += d;
  return s;
}

int64_t FieldConfig::layer_in(int64_t l) const { return l == 0 ? input_dim() : width; }

int64_t FieldConfig::layer_out(int64_t l) const {
  if (l == depth) return output_dim;
  if (has_skip() && l == skip_layer - 1) return width - input_dim();
  return width;
}

std::vector<LayerShape> FieldConfig::layer_shapes() const {
  std::vector<LayerShape> s;
  for (int64_t l = 0; l < num_layers(); ++l) s.push_back({layer_out(l), layer_in(l)});
  return s;
}

std::vector<int64_t> FieldConfig::kept_ranks(int64_t k) const {
  std::vector<int64_t> out;
  for (const auto& s : layer_shapes()) out.push_back(std::min({k, s.out, s.in}));
  return out;
}

void FieldConfig::validate(const std::string& where) const {
  auto bad = [&](const std::string& what) { throw InputError("invalid field network: " + what, where); };
  if (kind != "shape" && kind != "motion") bad("kind '" + kind + "' (expected shape or motion)");
  const size_t want = kind == "shape" ? 1 : 2;
  if (code_dims.size() != want)
    bad("a " + kind + " field has " + std::to_string(want) + " code sizes, found " + std::to_string(code_dims.size()));
  for (int64_t d : code_dims)
    if (d < 1 || d > kMaxCodeDim) bad("code size " + std::to_string(d) + " outside [1, " + std::to_string(kMaxCodeDim) + "]");
  if (frequencies < 0 || frequencies > kMaxFrequencies)
    bad("frequencies " + std::to_string(frequencies) + " outside [0, " + std::to_string(kMaxFrequencies) + "]");
  if (depth < 1 || depth > kMaxFieldDepth) bad("depth " + std::to_string(depth));
  if (width < 1 || width > kMaxFieldWidth) bad("width " + std::to_string(width));
  if (output != "tanh" && output != "offset") bad("output '" + output + "' (expected tanh or offset)");
  if (output == "tanh" && output_dim != 1) bad("a tanh output has 1 value, not " + std::to_string(output_dim));
  if (output == "offset" && output_dim != 3) bad("an offset output has 3 values, not " + std::to_string(output_dim));
  if (has_skip() && width <= input_dim())
    bad("width " + std::to_string(width) + " must exceed the input size " + std::to_string(input_dim()) +
        " (codes + encoding) for the skip connection");
}

json FieldConfig::to_json() const {
  return {{"kind", kind},           {"code_dims", code_dims}, {"frequencies", frequencies},
          {"width", width},         {"depth", depth},         {"skip_layer", skip_layer},
          {"output_dim", output_dim}, {"output", output},     {"weight_norm", weight_norm}};
}

FieldConfig FieldConfig::from_json(const json& raw, const std::string& where) {
  const json j = json_object(raw, "network", where);
  FieldConfig c;
  c.kind = json_get<std::string>(j, "kind", where);
  c.code_dims = json_get<std::vector<int64_t>>(j, "code_dims", where);
  c.frequencies = json_get<int64_t>(j, "frequencies", where);
  c.width = json_get<int64_t>(j, "width", where);
  c.depth = json_get<int64_t>(j, "depth", where);
  c.skip_layer = json_get<int64_t>(j, "skip_layer", where);
  c.output_dim = json_get<int64_t>(j, "output_dim", where);
  c.output = json_get<std::string>(j, "output", where);
  c.weight_norm = j.contains("weight_norm") ? json_get<bool>(j, "weight_norm", where) : true;
  c.validate(where);
  return c;
}

}  // namespace dnf::formats
