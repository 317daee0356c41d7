// Preset loading and command-line overrides (see preset.hpp).
#include "common/cli/preset.hpp"

#include <fstream>

#include "common/io/error.hpp"

namespace dnf::cli {

nlohmann::json load_preset(const std::string& name_or_path) {
  const auto& builtin = embedded_presets();
  std::string text;
  std::string where = name_or_path;
  if (auto it = builtin.find(name_or_path); it != builtin.end()) {
    text = it->second;
    where = "preset " + name_or_path;
  } else {
    std::ifstream in(name_or_path);
    if (!in) {
      std::string names;
      for (const auto& [n, _] : builtin) names += (names.empty() ? "" : ", ") + n;
      throw UsageError("unknown preset '" + name_or_path + "'", "use one of " + names + " or a JSON file");
    }
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  try {
    auto j = nlohmann::json::parse(text);
    if (!j.is_object()) throw InputError("preset is not a JSON object", where);
    if (!j.contains("name")) j["name"] = name_or_path;
    return j;
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(std::string("preset is not valid JSON: ") + e.what(), where);
  }
}

PresetOptions::PresetOptions(CLI::App& app, std::string section, std::string default_preset)
    : section_(std::move(section)), preset_(std::move(default_preset)), app_(app) {
  app_.add_option("--preset", preset_, "Settings preset: paper, demo, tiny or a JSON file")->capture_default_str();
}

void PresetOptions::add(const std::string& key, const std::string& help) { add_from(section_, key, help); }

void PresetOptions::add_from(const std::string& section, const std::string& key, const std::string& help) {
  auto e = std::make_unique<Entry>();
  e->section = section;
  e->key = key;
  std::string flag = key;
  for (char& c : flag)
    if (c == '_') c = '-';
  Entry* raw = e.get();
  app_.add_option_function<std::string>(
          "--" + flag,
          [raw](const std::string& v) {
            raw->value = v;
            raw->given = true;
          },
          help + " (default: from the preset)")
      ->type_name("VALUE");
  entries_.push_back(std::move(e));
}

static nlohmann::json parse_like(const nlohmann::json& like, const std::string& text, const std::string& flag) {
  try {
    if (like.is_boolean()) {
      if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
      if (text == "false" || text == "0" || text == "off" || text == "no") return false;
      throw std::invalid_argument("not a boolean");
    }
    if (like.is_number_integer()) {
      size_t used = 0;
      const long long v = std::stoll(text, &used);
      if (used != text.size()) throw std::invalid_argument("not an integer");
      return v;
    }
    if (like.is_number()) {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("not a number");
      return v;
    }
    if (like.is_array() || like.is_object()) return nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw UsageError("--" + flag + " " + text + ": expected a value like " + like.dump());
  }
  return text;
}

nlohmann::json PresetOptions::resolve_all() const {
  nlohmann::json all = load_preset(preset_);
  for (const auto& e : entries_) {
    if (!e->given) continue;
    nlohmann::json& sec = e->section.empty() ? all : all[e->section];
    const nlohmann::json like = sec.contains(e->key) ? sec[e->key] : nlohmann::json(e->value);
    sec[e->key] = parse_like(like, e->value, e->key);
  }
  return all;
}

nlohmann::json PresetOptions::resolve() const {
  const nlohmann::json all = resolve_all();
  nlohmann::json sec = all.contains(section_) ? all[section_] : nlohmann::json::object();
  if (!sec.is_object()) throw InputError("preset section '" + section_ + "' is not an object", "preset " + preset_);
  sec["preset"] = all.value("name", preset_);
  for (const auto& e : entries_)
    if (e->section != section_) {
      const nlohmann::json& other = e->section.empty() ? all : all[e->section];
      if (other.contains(e->key)) sec[e->key] = other[e->key];
    }
  return sec;
}

nlohmann::json require(const nlohmann::json& section, const std::string& key, const std::string& where) {
  if (!section.contains(key))
    throw InputError("preset has no value for '" + key + "'", where, "add it to the preset or pass --" + key);
  return section[key];
}

}  // namespace dnf::cli
