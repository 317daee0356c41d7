// dnf.shape-prior / dnf.motion-prior files (train-shape, train-motion): a diffusion
// transformer's parameters by module path, its configuration, the optional feature
// standardisation and the loss curve (docs/formats.md "Diffusion priors").
#pragma once
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/io/h5.hpp"

namespace dnf::formats {

struct PriorFile {
  std::string kind;                                     // "shape" | "motion"
  nlohmann::json model = nlohmann::json::object();      // the model configuration (diffusion parses it)
  nlohmann::json diffusion = nlohmann::json::object();  // timesteps, betas, schedule, prediction
  // Every parameter and buffer under its module path with '/' separators ("blocks/0/attn/q/weight").
  std::map<std::string, h5::Array<float>> parameters;
  // Optional standardisation z = (x - mean) / std; empty when the prior was trained without it.
  h5::Array<float> feature_mean, feature_std, condition_mean, condition_std;
  std::vector<float> loss;
};

std::string prior_format(const std::string& kind);  // "dnf.<kind>-prior"

void write_prior_file(h5::Writer& w, const PriorFile& p);
// Checks format and version, that `model` and `diffusion` are JSON objects, finite parameters
// and positive standard deviations; the model code checks the shapes against its configuration.
PriorFile read_prior_file(const h5::Reader& r, const std::string& kind);
PriorFile read_prior_file(const std::string& path, const std::string& kind);

}  // namespace dnf::formats
