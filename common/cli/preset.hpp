// Presets: named sets of every training/generation setting (pipelines/presets/*.json, compiled
// in). `--preset NAME|FILE` picks one (default demo) and every key a program reads can be
// overridden by its own option (--epochs 20). Keys are declared once (settings.hpp); resolved
// values are checked against their declarations and go into each output's `config`.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/cli/program.hpp"
#include "common/cli/settings.hpp"

namespace dnf::cli {

const std::map<std::string, std::string>& embedded_presets();  // generated at build time
// A built-in name ("paper", "demo", "tiny") or a path to a JSON file.
nlohmann::json load_preset(const std::string& name_or_path);
// A preset's text: a JSON object nested at most kMaxPresetDepth deep (InputError naming `where`
// otherwise); `name` fills a missing "name".
inline constexpr int kMaxPresetDepth = 32;
nlohmann::json parse_preset(const std::string& text, const std::string& where, const std::string& name);
// Section `section` of a whole preset checked against `keys`: every key present and in range
// (InputError naming `where` and the key), top-level keys taken from the preset's top level.
// `given(key)` returns the command-line text of an overridden key (null when not given), so a
// bad value that came from the command line is a UsageError naming the option instead.
nlohmann::json check_preset_section(const nlohmann::json& all, const std::string& section, const KeyTable& keys,
                                    const std::string& where,
                                    const std::function<const std::string*(const Key&)>& given = {});

class PresetOptions {
 public:
  // Registers --preset and one option per key (--<key with dashes>) on `prog`. `section` is the
  // preset object the keys belong to ("shape_field"), or alternatives "shape_dict|motion_dict"
  // when the program picks one after parsing (resolve(section)). --help shows each key's value
  // in the chosen preset and its valid range.
  PresetOptions(Program& prog, std::string section, KeyTable keys, std::string default_preset = "demo");
  // After parsing: the section with the overrides applied and every declared key checked
  // (UsageError naming the option and its range for a bad command-line value, InputError naming
  // the preset for a bad preset value), the top-level keys copied in, plus "preset": name.
  nlohmann::json resolve(const std::string& section = "") const;
  // The whole preset, overrides applied (not checked).
  nlohmann::json resolve_all() const;
  const std::string& preset_name() const { return preset_; }
  // Whether the option of `key` was given on the command line.
  bool given(const std::string& key) const;

 private:
  struct Entry {
    Key key;
    std::string value;  // raw command-line text
    bool given = false;
    CLI::Option* option = nullptr;
  };
  void describe(nlohmann::json& options) const;
  void show_preset_values() const;
  // The preset's value of `e` in each section it belongs to ({section: value}), or null.
  nlohmann::json values_in(const nlohmann::json& preset, const Entry& e) const;
  std::string section_;
  std::vector<std::string> sections_;
  std::string preset_;
  std::vector<std::unique_ptr<Entry>> entries_;
};

std::string option_name(const std::string& key);  // "lr_decoder" -> "--lr-decoder"

}  // namespace dnf::cli
