// Reading and writing dnf.shape-dict / dnf.motion-dict files (docs/formats.md).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "common/dictionary/layout.hpp"
#include "common/dictionary/network.hpp"
#include "common/io/h5.hpp"

namespace dnf::dictionary {

inline std::string dict_format(const std::string& kind) { return "dnf." + kind + "-dict"; }

struct DictionaryFile {
  std::string path;
  FieldConfig config;
  int64_t k = 0, r = 0;
  std::vector<TokenPiece> layout;
  DictionaryNetwork net{nullptr};
  int64_t num_instances = 0;
  int64_t num_frames = 1;           // motion: F
  std::vector<std::string> names;   // [I]
  std::vector<float> features;      // [I, D] or [I, F, D]
  std::vector<float> shape_codes;   // motion: [I, Ls]
};

// Checks format, version, the network attribute, every layer's shape, the token layout against
// the network and the feature shapes; InputError (exit 3) naming the file and dataset.
DictionaryFile read_dictionary_file(const std::string& path);

// What svd-compress stores besides the network.
struct DictionaryOutput {
  torch::Tensor features;      // (I, D) shape, (I, F, D) motion
  torch::Tensor codes;         // (I, Ls) shape, (I, F, Lm) motion
  torch::Tensor shape_codes;   // motion: (I, Ls)
  std::vector<std::string> names;
  std::vector<double> energy;  // per layer
  std::vector<double> loss;    // per epoch
  torch::Tensor error_field, error_before, error_after;  // per instance (I) or (I, F)
  nlohmann::json quality;      // summary (means, metric name)
};

void write_dictionary_file(h5::Writer& w, DictionaryNetwork& net, const DictionaryOutput& out);

}  // namespace dnf::dictionary
