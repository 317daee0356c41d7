// Preset key declarations (see settings.hpp).
#include "common/cli/settings.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dnf::cli {

namespace {
std::string number_text(double v) {
  if (std::abs(v) >= 1e15) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  if (v == std::floor(v)) return std::to_string(static_cast<long long>(v));
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}
}  // namespace

std::string Key::range_text() const {
  switch (type) {
    case Type::Integer:
    case Type::Real:
      return "[" + number_text(min) + ", " + number_text(max) + "]";
    case Type::Boolean:
      return "true | false";
    case Type::Text: {
      std::string s;
      for (const auto& c : choices) s += (s.empty() ? "" : " | ") + c;
      return s.empty() ? "any text" : s;
    }
  }
  return "";
}

std::string Key::type_text() const {
  switch (type) {
    case Type::Integer: return "integer";
    case Type::Real: return "number";
    case Type::Boolean: return "boolean";
    case Type::Text: return "text";
  }
  return "";
}

std::string Key::check(const nlohmann::json& v) const {
  switch (type) {
    case Type::Integer:
      if (!v.is_number_integer()) return "must be an integer in " + range_text();
      if (v.is_number_unsigned() ? double(v.get<uint64_t>()) > max : (double(v.get<int64_t>()) < min || double(v.get<int64_t>()) > max))
        return "must be in " + range_text();
      return "";
    case Type::Real:
      if (!v.is_number() || !std::isfinite(v.get<double>())) return "must be a number in " + range_text();
      if (v.get<double>() < min || v.get<double>() > max) return "must be in " + range_text();
      return "";
    case Type::Boolean:
      return v.is_boolean() ? "" : "must be true or false";
    case Type::Text:
      if (!v.is_string()) return "must be one of " + range_text();
      if (choices.empty()) return "";
      for (const auto& c : choices)
        if (v.get<std::string>() == c) return "";
      return "must be one of " + range_text();
  }
  return "";
}

nlohmann::json Key::parse(const std::string& text) const {
  switch (type) {
    case Type::Integer: {
      size_t used = 0;
      const long long v = std::stoll(text, &used);
      if (used != text.size()) throw std::invalid_argument("not an integer");
      return v;
    }
    case Type::Real: {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("not a number");
      return v;
    }
    case Type::Boolean:
      if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
      if (text == "false" || text == "0" || text == "off" || text == "no") return false;
      throw std::invalid_argument("not a boolean");
    case Type::Text:
      return text;
  }
  return text;
}

Key integer_key(std::string name, double min, double max, std::string help) {
  Key k;
  k.name = std::move(name);
  k.type = Key::Type::Integer;
  k.min = min;
  k.max = max;
  k.help = std::move(help);
  return k;
}

Key real_key(std::string name, double min, double max, std::string help) {
  Key k = integer_key(std::move(name), min, max, std::move(help));
  k.type = Key::Type::Real;
  return k;
}

Key bool_key(std::string name, std::string help) {
  Key k;
  k.name = std::move(name);
  k.type = Key::Type::Boolean;
  k.help = std::move(help);
  return k;
}

Key text_key(std::string name, std::vector<std::string> choices, std::string help) {
  Key k;
  k.name = std::move(name);
  k.type = Key::Type::Text;
  k.choices = std::move(choices);
  k.help = std::move(help);
  return k;
}

Key frames_key(double min, std::string help) {
  Key k = integer_key("frames", min, 100000, std::move(help));
  k.top_level = true;
  return k;
}

}  // namespace dnf::cli
