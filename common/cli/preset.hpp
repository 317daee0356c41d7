// Presets: named sets of every training/generation setting (pipelines/presets/*.json, compiled
// in). `--preset NAME|FILE` picks one (default demo) and every value of a program's section can
// be overridden by its own option, e.g. --epochs 20; the resolved values go into `config`.
#pragma once
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace dnf::cli {

const std::map<std::string, std::string>& embedded_presets();  // generated at build time
// A built-in name ("paper", "demo", "tiny") or a path to a JSON file.
nlohmann::json load_preset(const std::string& name_or_path);

class PresetOptions {
 public:
  // Registers --preset on `app`. `section` is the preset's object for this program
  // ("shape_field", ...); keys are declared with add().
  PresetOptions(CLI::App& app, std::string section, std::string default_preset = "demo");
  // Declares --<key with dashes> overriding section.key; its type follows the preset's value.
  void add(const std::string& key, const std::string& help);
  // Declares an override of a key in another section (e.g. "frames" at top level: section "").
  void add_from(const std::string& section, const std::string& key, const std::string& help);
  // After parsing: the preset's section with the overrides applied, plus "preset": name.
  nlohmann::json resolve() const;
  // The whole resolved preset (all sections, overrides applied).
  nlohmann::json resolve_all() const;
  const std::string& preset_name() const { return preset_; }

 private:
  struct Entry {
    std::string section, key;
    std::string value;  // raw command-line text, empty = not given
    bool given = false;
  };
  std::string section_;
  std::string preset_;
  std::vector<std::unique_ptr<Entry>> entries_;
  CLI::App& app_;
};

// Typed access with a clear error when a preset lacks a key.
nlohmann::json require(const nlohmann::json& section, const std::string& key, const std::string& where);

}  // namespace dnf::cli
