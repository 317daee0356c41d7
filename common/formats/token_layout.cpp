// Token layouts (see token_layout.hpp).
#include "common/formats/token_layout.hpp"

#include "common/formats/json_attr.hpp"
#include "common/io/error.hpp"

namespace dnf::formats {

using nlohmann::json;

TokenLayout code_layout(const FieldConfig& c) { return {{"code", c.feature_code_dim(), 0}}; }

TokenLayout token_layout(const FieldConfig& c, int64_t k, int64_t r) {
  TokenLayout t;
  int64_t off = 0;
  t.push_back({"code", c.feature_code_dim(), off});
  off += c.feature_code_dim();
  const auto ks = c.kept_ranks(k);
  for (size_t l = 0; l < ks.size(); ++l) {
    t.push_back({"layer" + std::to_string(l), ks[l] + r, off});
    off += ks[l] + r;
  }
  return t;
}

json layout_to_json(const TokenLayout& layout) {
  json j = json::array();
  for (const auto& p : layout) j.push_back({{"name", p.name}, {"length", p.length}});
  return j;
}

TokenLayout layout_from_json(const json& raw, const std::string& where) {
  const json j = json_array(raw, "token_layout", where);
  if (j.empty() || j.size() > 4096) throw InputError("token_layout must list 1 to 4096 pieces", where);
  TokenLayout t;
  int64_t off = 0;
  for (const auto& p : j) {
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("length") ||
        !p["length"].is_number_integer() || p["length"].get<int64_t>() < 1 || p["length"].get<int64_t>() > (1 << 24))
      throw InputError("token_layout entries need a name and a length in [1, 2^24]", where);
    t.push_back({p["name"].get<std::string>(), p["length"].get<int64_t>(), off});
    off += t.back().length;
  }
  return t;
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

std::string layout_text(const TokenLayout& l) { return layout_to_json(l).dump(); }

}  // namespace dnf::formats
