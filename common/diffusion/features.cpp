// Reading feature files for the diffusion models.
#include "common/diffusion/features.hpp"

#include <cmath>
#include <map>

#include "common/io/error.hpp"
#include "common/io/h5.hpp"

namespace dnf::diffusion {

namespace {
FeatureSet read_features(const std::string& path, const std::string& format, bool motion) {
  h5::Reader r(path);
  r.expect_format(format, 1);
  FeatureSet s;
  s.path = path;
  if (!r.has_attr("", "token_layout")) throw InputError("no token_layout attribute", path);
  try {
    s.layout = layout_from_json(r.attr("", "token_layout"));
  } catch (const std::exception& e) {
    throw InputError(std::string("bad token_layout: ") + e.what(), path);
  }
  const int64_t D = layout_size(s.layout);
  auto f = motion ? r.read_f32("features", {-1, -1, D}) : r.read_f32("features", {-1, D});
  const int64_t I = f.dim(0);
  if (I < 1) throw InputError("no instances in dataset features", path);
  if (motion && f.dim(1) < 1) throw InputError("no frames in dataset features", path);
  for (size_t i = 0; i < f.data.size(); ++i)
    if (!std::isfinite(f.data[i])) throw InputError("dataset features holds a non-finite value", path);
  s.names = r.read_strings("names", I);
  std::map<std::string, int> seen;
  for (const auto& n : s.names)
    if (seen[n]++) throw InputError("name '" + n + "' appears twice in dataset names", path);
  s.features = torch::from_blob(f.data.data(), f.shape, torch::kFloat).clone();
  return s;
}
}  // namespace

FeatureSet read_shape_features(const std::string& path) { return read_features(path, "dnf.shape-dict", false); }
FeatureSet read_motion_features(const std::string& path) { return read_features(path, "dnf.motion-dict", true); }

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
