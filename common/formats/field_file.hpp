// dnf.shape-field / dnf.motion-field files (fit-shape, fit-motion): a trained auto-decoder's
// layers, codes, sequence names and loss curve (docs/formats.md "Shape and motion fields").
#pragma once
#include <string>
#include <vector>

#include "common/formats/field_config.hpp"
#include "common/io/h5.hpp"

namespace dnf::formats {

// One linear layer as stored: weight-normalised hidden layers keep direction v (out, in) and
// per-row norm g (out); plain layers keep the weight (out, in).
struct FieldLayer {
  bool weight_norm = false;
  h5::Array<float> weight;  // weight_v when weight_norm, else weight: (out, in)
  h5::Array<float> g;       // weight_g (out), weight-normalised layers only
  h5::Array<float> bias;    // (out)
};

struct FieldFile {
  FieldConfig config;
  std::vector<FieldLayer> layers;  // config.num_layers() of them
  h5::Array<float> codes;          // shape: (I, Ls); motion: (I, F, Lm)
  h5::Array<float> shape_codes;    // motion only: (I, Ls)
  std::vector<std::string> names;  // (I)
  std::vector<float> loss;         // per epoch
};

const char* field_format(const std::string& kind);  // "dnf.shape-field" | "dnf.motion-field"
// The kind of a field file from its `format` ("shape" | "motion"); InputError otherwise.
std::string field_file_kind(const h5::Reader& r);

void write_field_file(h5::Writer& w, const FieldFile& f);
// kind "shape", "motion" or "" (either). Checks the format, the `network` attribute, every
// layer against it, the codes and names, finite values; InputError naming file and dataset.
FieldFile read_field_file(const h5::Reader& r, const std::string& kind = "");
FieldFile read_field_file(const std::string& path, const std::string& kind = "");

}  // namespace dnf::formats
