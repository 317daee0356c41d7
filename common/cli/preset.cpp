// Preset loading, command-line overrides and their checks (see preset.hpp).
#include "common/cli/preset.hpp"

#include <unistd.h>

#include <algorithm>
#include <vector>

#include "common/io/atomic_file.hpp"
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
    if (access(name_or_path.c_str(), F_OK) != 0) {
      std::string names;
      for (const auto& [n, _] : builtin) names += (names.empty() ? "" : ", ") + n;
      throw UsageError("unknown preset '" + name_or_path + "'", "use one of " + names + " or a JSON file");
    }
    const std::vector<char> bytes = io::read_all(name_or_path);  // a folder or an unreadable file: exit 3
    text.assign(bytes.begin(), bytes.end());
  }
  return parse_preset(text, where, name_or_path);
}

nlohmann::json parse_preset(const std::string& text, const std::string& where, const std::string& name) {
  nlohmann::json j;
  try {
    // Deeper values than any preset has are refused while parsing (printing one back would recurse).
    j = nlohmann::json::parse(text, [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > kMaxPresetDepth)
        throw InputError("preset nests deeper than " + std::to_string(kMaxPresetDepth) + " levels", where);
      return true;
    });
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("preset is not valid JSON: ") + e.what(), where);
  }
  if (!j.is_object()) throw InputError("preset is not a JSON object", where);
  if (!j.contains("name")) j["name"] = name;
  if (!j["name"].is_string()) throw InputError("preset's \"name\" is not a string", where);
  return j;
}

nlohmann::json check_preset_section(const nlohmann::json& all, const std::string& section, const KeyTable& keys,
                                    const std::string& where,
                                    const std::function<const std::string*(const Key&)>& given) {
  if (!all.is_object()) throw InputError("preset is not a JSON object", where);
  nlohmann::json sec = all.contains(section) ? all[section] : nlohmann::json::object();
  if (!sec.is_object()) throw InputError("section '" + section + "' is not a JSON object", where);
  for (const Key& key : keys) {
    if (!key.only_section.empty() && key.only_section != section) continue;
    const nlohmann::json& from = key.top_level ? all : sec;
    const std::string path = key.top_level ? key.name : section + "." + key.name;
    if (!from.contains(key.name))
      throw InputError("preset has no value for " + path, where, "add it to the preset or pass " + option_name(key.name));
    const nlohmann::json v = from[key.name];
    const std::string problem = key.check(v);
    if (!problem.empty()) {
      if (const std::string* text = given ? given(key) : nullptr)
        throw UsageError(option_name(key.name) + " " + *text + ": " + problem);
      throw InputError(path + " " + v.dump() + " " + problem, where);
    }
    sec[key.name] = v;
  }
  return sec;
}

std::string option_name(const std::string& key) {
  std::string flag = key;
  for (char& c : flag)
    if (c == '_') c = '-';
  return "--" + flag;
}

PresetOptions::PresetOptions(Program& prog, std::string section, KeyTable keys, std::string default_preset)
    : section_(std::move(section)), preset_(std::move(default_preset)) {
  for (size_t start = 0; start <= section_.size();) {
    const size_t bar = std::min(section_.find('|', start), section_.size());
    if (bar > start) sections_.push_back(section_.substr(start, bar - start));
    start = bar + 1;
  }
  prog.app().add_option("--preset", preset_, "Settings preset: paper, demo, real, tiny or a JSON file")->capture_default_str();
  for (auto& k : keys) {
    auto e = std::make_unique<Entry>();
    e->key = std::move(k);
    Entry* raw = e.get();
    e->option = prog.app()
                    .add_option_function<std::string>(
                        option_name(raw->key.name),
                        [raw](const std::string& v) {
                          raw->value = v;
                          raw->given = true;
                        },
                        raw->key.help + " (" + raw->key.range_text() + "; default from the preset)")
                    ->type_name(raw->key.type == Key::Type::Integer ? "INT" : raw->key.type == Key::Type::Real ? "NUM"
                                                                         : raw->key.type == Key::Type::Boolean ? "BOOL"
                                                                                                               : "TEXT");
    entries_.push_back(std::move(e));
  }
  prog.add_help_hook([this] { show_preset_values(); });
  prog.add_describer([this](nlohmann::json& options) { describe(options); });
}

bool PresetOptions::given(const std::string& key) const {
  for (const auto& e : entries_)
    if (e->key.name == key) return e->given;
  return false;
}

nlohmann::json PresetOptions::resolve_all() const {
  nlohmann::json all = load_preset(preset_);
  for (const auto& e : entries_) {
    if (!e->given) continue;
    nlohmann::json value;
    try {
      value = e->key.parse(e->value);
    } catch (const std::exception&) {
      throw UsageError(option_name(e->key.name) + " " + e->value + ": " + e->key.check(nlohmann::json()));
    }
    if (e->key.top_level) all[e->key.name] = value;
    else
      for (const auto& s : sections_)
        if (e->key.only_section.empty() || e->key.only_section == s) all[s][e->key.name] = value;
  }
  return all;
}

nlohmann::json PresetOptions::resolve(const std::string& section_arg) const {
  const std::string section = section_arg.empty() ? sections_.front() : section_arg;
  const nlohmann::json all = resolve_all();
  KeyTable keys;
  for (const auto& e : entries_) keys.push_back(e->key);
  nlohmann::json sec = check_preset_section(all, section, keys, "preset " + all.value("name", preset_),
                                            [this](const Key& k) -> const std::string* {
                                              for (const auto& e : entries_)
                                                if (e->key.name == k.name && e->given) return &e->value;
                                              return nullptr;
                                            });
  sec["preset"] = all.value("name", preset_);
  return sec;
}

nlohmann::json PresetOptions::values_in(const nlohmann::json& preset, const Entry& e) const {
  if (e.key.top_level) return preset.contains(e.key.name) ? preset[e.key.name] : nlohmann::json();
  nlohmann::json out = nlohmann::json::object();
  for (const auto& s : sections_)
    if ((e.key.only_section.empty() || e.key.only_section == s) && preset.contains(s) && preset[s].contains(e.key.name))
      out[s] = preset[s][e.key.name];
  if (out.empty()) return nlohmann::json();
  return sections_.size() == 1 ? out.begin().value() : out;
}

void PresetOptions::show_preset_values() const {
  nlohmann::json all;
  try {
    all = load_preset(preset_);
  } catch (const std::exception&) {
    return;  // the usage error comes when the program runs
  }
  for (const auto& e : entries_) {
    const nlohmann::json v = values_in(all, *e);
    std::string shown = v.is_null() ? "not set" : v.dump();
    if (v.is_object()) {
      shown.clear();
      for (const auto& [s, x] : v.items()) shown += (shown.empty() ? "" : ", ") + s + " " + x.dump();
    }
    e->option->description(e->key.help + " (" + e->key.range_text() + "; preset " + all.value("name", preset_) + ": " +
                           shown + ")");
  }
}

void PresetOptions::describe(nlohmann::json& options) const {
  nlohmann::json presets = nlohmann::json::object();
  for (const auto& [name, _] : embedded_presets()) presets[name] = load_preset(name);
  for (const auto& e : entries_) {
    nlohmann::json& o = options[option_name(e->key.name)];
    o["help"] = e->key.help;
    o["type"] = e->key.type_text();
    o["range"] = e->key.range_text();
    std::string where = e->key.top_level ? "" : e->key.only_section.empty() ? section_ : e->key.only_section;
    o["preset_key"] = where.empty() ? e->key.name : where + "." + e->key.name;
    for (const auto& [name, p] : presets.items()) o["presets"][name] = values_in(p, *e);
  }
}

}  // namespace dnf::cli
