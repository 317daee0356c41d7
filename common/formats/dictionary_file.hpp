// dnf.shape-dict / dnf.motion-dict files (svd-compress): the SVD dictionary of a trained field
// and the per-instance features the diffusion models learn (docs/formats.md "Dictionaries").
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/formats/field_config.hpp"
#include "common/formats/token_layout.hpp"
#include "common/io/h5.hpp"

namespace dnf::formats {

// Layer l: y = U (exp(sigma) * (Vt h)) + bias + Ru (exp(rho) * (Rv h)).
struct DictionaryLayer {
  h5::Array<float> U;     // (out, k_l), frozen
  h5::Array<float> Vt;    // (k_l, in), frozen
  h5::Array<float> bias;  // (out), frozen
  h5::Array<float> Ru;    // (out, r), fine-tuned
  h5::Array<float> Rv;    // (r, in), fine-tuned
};

struct DictionaryFile {
  FieldConfig config;                  // the field's network
  int64_t k = 0, r = 0;
  std::vector<int64_t> ranks;          // k_l per layer
  TokenLayout layout;                  // pieces of one feature
  std::vector<DictionaryLayer> layers;  // empty when read without the network
  // Set when the features hold only the code (layout = code_layout): every instance's per-layer
  // coefficients [sigma_l | rho_l] (sum of k_l + r values), as for variant "svd" or "latent".
  h5::Array<float> shared_coefficients;
  std::string variant = "dnf";          // "dnf" (fine-tuned), "svd" (truncated, none) or "latent" (full rank)
  h5::Array<float> features;           // (I, D) shape, (I, F, D) motion
  h5::Array<float> codes;              // (I, Ls) shape, (I, F, Lm) motion
  h5::Array<float> shape_codes;        // motion: (I, Ls), the z_s the motion network takes
  std::vector<std::string> names;      // (I)
  std::vector<double> energy;          // per layer, fraction of sum(s^2) kept
  std::vector<float> loss;             // per fine-tuning epoch
  h5::Array<float> quality_field, quality_before, quality_after;  // per instance (I) or (I, F)
  nlohmann::json quality = nlohmann::json::object();              // summary (metric, means)

  int64_t num_instances() const { return features.shape.empty() ? 0 : features.dim(0); }
  int64_t num_frames() const { return config.kind == "motion" && features.shape.size() == 3 ? features.dim(1) : 1; }
  int64_t feature_dim() const { return layout_size(layout); }
};

std::string dictionary_format(const std::string& kind);  // "dnf.<kind>-dict"

void write_dictionary_file(h5::Writer& w, const DictionaryFile& f);
// kind "shape", "motion" or "" (either). Checks format, network, the token layout against the
// network, every layer's shape (unless !with_network), features, names and codes; InputError
// naming the file and the dataset.
DictionaryFile read_dictionary_file(const h5::Reader& r, const std::string& kind = "", bool with_network = true);
DictionaryFile read_dictionary_file(const std::string& path, const std::string& kind = "", bool with_network = true);

}  // namespace dnf::formats
