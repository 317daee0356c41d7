// Field structure, layer shapes and token layout (see layout.hpp).
#include "common/dictionary/layout.hpp"

#include <algorithm>

#include "common/io/error.hpp"

namespace dnf::dictionary {

using nlohmann::json;

namespace {

json parsed(const json& j) {
  if (j.is_string()) {
    try {
      return json::parse(j.get<std::string>());
    } catch (const json::parse_error&) {
      return j;
    }
  }
  return j;
}

int64_t positive(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number_integer())
    throw InputError(std::string("network attribute has no integer '") + key + "'", where);
  const int64_t v = j[key].get<int64_t>();
  if (v <= 0) throw InputError(std::string("network attribute '") + key + "' must be positive", where);
  return v;
}

}  // namespace

int64_t FieldConfig::code_total() const {
  int64_t s = 0;
  for (int64_t d : code_dims) s += d;
  return s;
}

FieldConfig FieldConfig::from_json(const json& raw, const std::string& where) {
  const json j = parsed(raw);
  if (!j.is_object()) throw InputError("network attribute is not a JSON object", where);
  FieldConfig c;
  if (!j.contains("kind") || !j["kind"].is_string()) throw InputError("network attribute has no 'kind'", where);
  c.kind = j["kind"].get<std::string>();
  if (c.kind != "shape" && c.kind != "motion")
    throw InputError("network kind '" + c.kind + "' is neither shape nor motion", where);
  if (!j.contains("code_dims") || !j["code_dims"].is_array())
    throw InputError("network attribute has no 'code_dims' list", where);
  for (const auto& d : j["code_dims"]) {
    if (!d.is_number_integer() || d.get<int64_t>() <= 0)
      throw InputError("network 'code_dims' must hold positive integers", where);
    c.code_dims.push_back(d.get<int64_t>());
  }
  const size_t want = c.kind == "shape" ? 1 : 2;
  if (c.code_dims.size() != want)
    throw InputError("network 'code_dims' of a " + c.kind + " field must have " + std::to_string(want) +
                         " entries, found " + std::to_string(c.code_dims.size()),
                     where);
  c.frequencies = positive(j, "frequencies", where);
  c.width = positive(j, "width", where);
  c.depth = positive(j, "depth", where);
  c.skip_layer = j.contains("skip_layer") && j["skip_layer"].is_number_integer() ? j["skip_layer"].get<int64_t>() : 0;
  c.output_dim = positive(j, "output_dim", where);
  c.output = j.value("output", c.kind == "shape" ? std::string("tanh") : std::string("offset"));
  c.weight_norm = j.value("weight_norm", true);
  if (c.output != "tanh" && c.output != "offset")
    throw InputError("network output '" + c.output + "' is neither tanh nor offset", where);
  if (c.output == "offset" && c.output_dim != 3)
    throw InputError("an offset output needs output_dim 3", where);
  if (c.has_skip() && c.width <= c.input_dim())
    throw InputError("network width " + std::to_string(c.width) + " leaves no room for the skip input of " +
                         std::to_string(c.input_dim()) + " values", where);
  return c;
}

json FieldConfig::to_json() const {
  return json{{"kind", kind},       {"code_dims", code_dims}, {"frequencies", frequencies},
              {"width", width},     {"depth", depth},         {"skip_layer", skip_layer},
              {"output_dim", output_dim}, {"output", output}, {"weight_norm", weight_norm}};
}

std::vector<LayerShape> layer_shapes(const FieldConfig& c) {
  std::vector<LayerShape> s(static_cast<size_t>(c.num_layers()));
  const bool skip = c.has_skip();
  for (int64_t l = 0; l <= c.depth; ++l) {
    LayerShape& ls = s[l];
    ls.in = l == 0 ? c.input_dim() : c.width;
    if (l == c.depth)
      ls.out = c.output_dim;
    else if (skip && l == c.skip_layer - 1)
      ls.out = c.width - c.input_dim();
    else
      ls.out = c.width;
  }
  return s;
}

std::vector<int64_t> kept_ranks(const FieldConfig& c, int64_t k) {
  std::vector<int64_t> out;
  for (const auto& s : layer_shapes(c)) out.push_back(std::min({k, s.out, s.in}));
  return out;
}

std::vector<TokenPiece> token_layout(const FieldConfig& c, int64_t k, int64_t r) {
  std::vector<TokenPiece> t;
  int64_t off = 0;
  t.push_back({"code", c.feature_code_dim(), off});
  off += c.feature_code_dim();
  const auto ks = kept_ranks(c, k);
  for (size_t l = 0; l < ks.size(); ++l) {
    t.push_back({"layer" + std::to_string(l), ks[l] + r, off});
    off += ks[l] + r;
  }
  return t;
}

json token_layout_json(const std::vector<TokenPiece>& layout) {
  json j = json::array();
  for (const auto& p : layout) j.push_back({{"name", p.name}, {"length", p.length}});
  return j;
}

std::vector<TokenPiece> token_layout_from_json(const json& raw, const std::string& where) {
  const json j = parsed(raw);
  if (!j.is_array() || j.empty()) throw InputError("token_layout is not a non-empty JSON list", where);
  std::vector<TokenPiece> t;
  int64_t off = 0;
  for (const auto& p : j) {
    if (!p.is_object() || !p.contains("name") || !p.contains("length") || !p["length"].is_number_integer() ||
        p["length"].get<int64_t>() <= 0)
      throw InputError("token_layout entries need a name and a positive length", where);
    t.push_back({p["name"].get<std::string>(), p["length"].get<int64_t>(), off});
    off += t.back().length;
  }
  return t;
}

int64_t feature_dim(const std::vector<TokenPiece>& layout) {
  int64_t s = 0;
  for (const auto& p : layout) s += p.length;
  return s;
}

}  // namespace dnf::dictionary
