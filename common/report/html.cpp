// HTML helpers of the report page (see html.hpp).
#include "common/report/html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dnf::report {
using nlohmann::json;

std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.4g", v);
  }
  return buf;
}

std::string format_value(const json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_string()) return escape(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_null()) return "&ndash;";
  return json_html(v);
}

std::string table_html(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       const std::string& css_class) {
  std::string out = css_class.empty() ? "<table>" : "<table class=\"" + css_class + "\">";
  if (!header.empty()) {
    out += "<thead><tr>";
    for (const auto& h : header) out += "<th>" + h + "</th>";
    out += "</tr></thead>";
  }
  out += "<tbody>";
  for (const auto& r : rows) {
    out += "<tr>";
    for (const auto& c : r) out += "<td>" + c + "</td>";
    out += "</tr>";
  }
  return out + "</tbody></table>";
}

namespace {
bool is_flat_numbers(const json& v) {
  for (const auto& e : v)
    if (!e.is_number()) return false;
  return true;
}
bool all_objects(const json& v) {
  for (const auto& e : v)
    if (!e.is_object()) return false;
  return !v.empty();
}
}  // namespace

std::string json_html(const json& v) {
  if (v.is_array()) {
    if (v.empty()) return "[]";
    if (is_flat_numbers(v) && v.size() <= 16) {
      std::string out = "[";
      for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + format_number(v[i].get<double>());
      return out + "]";
    }
    if (all_objects(v)) {
      // Columns: every key of every row, in the order they first appear.
      std::vector<std::string> keys;
      for (const auto& e : v)
        for (auto it = e.begin(); it != e.end(); ++it)
          if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) keys.push_back(it.key());
      std::vector<std::string> header;
      for (const auto& k : keys) header.push_back(escape(k));
      std::vector<std::vector<std::string>> rows;
      for (const auto& e : v) {
        std::vector<std::string> r;
        for (const auto& k : keys) r.push_back(e.contains(k) ? format_value(e[k]) : "");
        rows.push_back(r);
      }
      return table_html(header, rows, "json");
    }
    std::string out = "<ol class=\"json\">";
    for (const auto& e : v) out += "<li>" + format_value(e) + "</li>";
    return out + "</ol>";
  }
  if (v.is_object()) {
    if (v.empty()) return "{}";
    std::string out = "<table class=\"json kv\"><tbody>";
    for (auto it = v.begin(); it != v.end(); ++it)
      out += "<tr><th>" + escape(it.key()) + "</th><td>" + format_value(*it) + "</td></tr>";
    return out + "</tbody></table>";
  }
  return format_value(v);
}

}  // namespace dnf::report
