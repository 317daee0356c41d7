// Preset keys declared once: name, type, valid range and help. The module that owns a preset
// section declares its keys (nn::field_keys for shape_field, ...); programs register them as
// options through PresetOptions, resolved values are checked against them, --help shows each
// one's value in the chosen preset, and docs/stages.md's option tables are generated from them
// (every program's hidden --describe-options, docs/gen-options.py).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::cli {

struct Key {
  enum class Type { Integer, Real, Boolean, Text };
  std::string name;                  // preset key ("epochs"); the option is --epochs
  Type type = Type::Integer;
  double min = 0, max = 0;           // numbers: the inclusive valid range
  std::vector<std::string> choices;  // text: the allowed values (empty: any)
  std::string help;
  bool top_level = false;            // a key of the preset's top level ("frames"), not of the section
  std::string only_section;          // a program with several sections: the one this key belongs to

  std::string range_text() const;    // "[1, 100000]", "fp32 | bf16 | auto", "true | false"
  std::string type_text() const;     // "integer", "number", "boolean", "text"
  // "" when `v` is a valid value, else what is wrong with it ("must be in [1, 100000]").
  std::string check(const nlohmann::json& v) const;
  // Parses command-line text as this key's type; throws std::invalid_argument.
  nlohmann::json parse(const std::string& text) const;
};
using KeyTable = std::vector<Key>;

Key integer_key(std::string name, double min, double max, std::string help);
Key real_key(std::string name, double min, double max, std::string help);
Key bool_key(std::string name, std::string help);
Key text_key(std::string name, std::vector<std::string> choices, std::string help);
// The top-level `frames` key (frames per training and generated sequence; 0 = all, where allowed).
Key frames_key(double min, std::string help);

// Upper bounds shared by many keys (big enough for any real run, small enough to catch typos).
inline constexpr double kMaxEpochs = 1e7, kMaxCount = 1e9, kMaxWidth = 65536;

}  // namespace dnf::cli
