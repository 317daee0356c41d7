// dnf.generated files (sample): generated shape features and motion features of any length,
// with their token layouts and how they were sampled (docs/formats.md "Generated features").
#pragma once
#include <string>
#include <vector>

#include "common/formats/token_layout.hpp"
#include "common/io/h5.hpp"

namespace dnf::formats {

struct GeneratedFile {
  h5::Array<float> shape_features;   // (N, Ds)
  h5::Array<float> motion_features;  // (N, T, Dm); may be absent (shape only) when read
  std::vector<std::string> names;    // (N)
  TokenLayout shape_layout, motion_layout;
  int64_t frames = 0, steps = 0, context = 0, window = 0;
  std::string context_mode;          // "renoise" | "clean"
  bool shapes_given = false;         // the shapes came from a dictionary (sample --shapes)

  int64_t count() const { return shape_features.shape.empty() ? 0 : shape_features.dim(0); }
  bool has_motion() const { return !motion_features.shape.empty(); }
};

void write_generated_file(h5::Writer& w, const GeneratedFile& g);
// Checks the format, the layouts against the feature sizes, names and finite values.
GeneratedFile read_generated_file(const h5::Reader& r);
GeneratedFile read_generated_file(const std::string& path);

}  // namespace dnf::formats
