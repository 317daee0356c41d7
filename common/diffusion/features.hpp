// The diffusion models' training data: the `features` of dnf.shape-dict / dnf.motion-dict
// files (svd-compress) with their token layout and sequence names, checked on reading.
#pragma once
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/diffusion/model_config.hpp"

namespace dnf::diffusion {

struct FeatureSet {
  std::string path;
  TokenLayout layout;
  std::vector<std::string> names;
  torch::Tensor features;  // shape: (I, D); motion: (I, F, D); float32, CPU
};

// Throws InputError (exit 3) naming the file when the format, layout, shapes or values are wrong.
FeatureSet read_shape_features(const std::string& path);
FeatureSet read_motion_features(const std::string& path);

// Rows of `set` for `names` (in that order); InputError naming the file for a missing name.
torch::Tensor select_by_name(const FeatureSet& set, const std::vector<std::string>& names);

}  // namespace dnf::diffusion
