// Reading feature files for the diffusion models.
#include "common/diffusion/features.hpp"

#include <cmath>
#include <map>

#include "common/formats/dictionary_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::diffusion {

namespace {
FeatureSet read_features(const std::string& path, const std::string& kind) {
  formats::DictionaryFile f = formats::read_dictionary_file(path, kind, /*with_network=*/false);
  FeatureSet s;
  s.path = path;
  s.layout = f.layout;
  s.names = f.names;
  s.features = nn::to_tensor(f.features);
  return s;
}
}  // namespace

FeatureSet read_shape_features(const std::string& path) { return read_features(path, "shape"); }
FeatureSet read_motion_features(const std::string& path) { return read_features(path, "motion"); }

torch::Tensor select_by_name(const FeatureSet& set, const std::vector<std::string>& names) {
  std::map<std::string, int64_t> index;
  for (size_t i = 0; i < set.names.size(); ++i) index[set.names[i]] = int64_t(i);
  std::vector<int64_t> rows;
  for (const auto& n : names) {
    auto it = index.find(n);
    if (it == index.end()) throw InputError("no sequence named '" + n + "'", set.path);
    rows.push_back(it->second);
  }
  return set.features.index_select(0, torch::tensor(rows, torch::kLong));
}

}  // namespace dnf::diffusion
