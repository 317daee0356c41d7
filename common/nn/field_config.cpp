// FieldConfig sizes and JSON (see field_config.hpp).
#include "common/nn/field_config.hpp"

#include "common/io/error.hpp"

namespace dnf::nn {

int64_t FieldConfig::code_dim() const {
  int64_t s = 0;
  for (int64_t d : code_dims) s += d;
  return s;
}

int64_t FieldConfig::layer_in(int64_t l) const {
  if (l == 0) return input_dim();
  return width;  // the skip layer's input [h (width - input_dim), input] is also width wide
}

int64_t FieldConfig::layer_out(int64_t l) const {
  if (l == depth) return output_dim;
  if (has_skip() && l == skip_layer - 1) return width - input_dim();
  return width;
}

void FieldConfig::validate(const std::string& where) const {
  auto bad = [&](const std::string& what) { throw InputError("invalid field network: " + what, where); };
  if (kind != "shape" && kind != "motion") bad("kind '" + kind + "' (expected shape or motion)");
  if (code_dims.empty()) bad("no code_dims");
  for (int64_t d : code_dims)
    if (d < 0) bad("negative code size");
  if (frequencies < 0 || frequencies > 30) bad("frequencies " + std::to_string(frequencies));
  if (depth < 1) bad("depth " + std::to_string(depth));
  if (width < 1) bad("width " + std::to_string(width));
  if (output_dim < 1) bad("output_dim " + std::to_string(output_dim));
  if (output != "tanh" && output != "offset") bad("output '" + output + "' (expected tanh or offset)");
  if (has_skip() && width <= input_dim())
    bad("width " + std::to_string(width) + " must exceed the input size " + std::to_string(input_dim()) +
        " (codes + encoding) for the skip connection");
}

nlohmann::json FieldConfig::to_json() const {
  return {{"kind", kind},           {"code_dims", code_dims}, {"frequencies", frequencies},
          {"width", width},         {"depth", depth},         {"skip_layer", skip_layer},
          {"output_dim", output_dim}, {"output", output},     {"weight_norm", weight_norm}};
}

FieldConfig FieldConfig::from_json(const nlohmann::json& j, const std::string& where) {
  FieldConfig c;
  try {
    c.kind = j.at("kind").get<std::string>();
    c.code_dims = j.at("code_dims").get<std::vector<int64_t>>();
    c.frequencies = j.at("frequencies").get<int64_t>();
    c.width = j.at("width").get<int64_t>();
    c.depth = j.at("depth").get<int64_t>();
    c.skip_layer = j.at("skip_layer").get<int64_t>();
    c.output_dim = j.at("output_dim").get<int64_t>();
    c.output = j.at("output").get<std::string>();
    c.weight_norm = j.value("weight_norm", true);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("bad field network description: ") + e.what(), where);
  }
  c.validate(where);
  return c;
}

}  // namespace dnf::nn
