// The neural field MLP (docs/formats.md "Shape and motion fields"; shape: codes + encoding ->
// tanh SDF; motion: shape code + motion code + encoding of a frame-0 point -> offset), and the
// trained field with its codes as stored in dnf.shape-field / dnf.motion-field files.
#pragma once
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/formats/field_config.hpp"
#include "common/io/h5.hpp"

namespace dnf::nn {

using formats::FieldConfig;

// y = x W^T + b with W = g * v / ||v_row|| (weight normalisation, one g per output).
// Parameters: weight_v (out, in), weight_g (out), bias (out); initialised like torch's
// Linear followed by torch.nn.utils.weight_norm (g = ||v_row||, so W starts equal to v).
class WeightNormLinearImpl : public torch::nn::Module {
 public:
  WeightNormLinearImpl(int64_t in, int64_t out);
  torch::Tensor weight() const;  // the folded W (out, in)
  torch::Tensor forward(const torch::Tensor& x) { return torch::nn::functional::linear(x, weight(), bias); }
  torch::Tensor weight_v, weight_g, bias;
};
TORCH_MODULE(WeightNormLinear);

// Children "layer0" .. "layer<depth>" (the HDF5 keys under network/): hidden layers are
// WeightNormLinear (or Linear when weight_norm is off), the output layer a Linear.
class FieldMLPImpl : public torch::nn::Module {
 public:
  explicit FieldMLPImpl(const FieldConfig& config);

  // Grouped evaluation: `code` (B, G, C) instance codes, `enc` (B, P, E) encoded points shared
  // by the G instances of a row (motion: G frames of one sequence; shape: G = 1).
  // Returns (B, G, P, output_dim). The code's share of the layers that see it is computed once
  // per instance, not once per point.
  torch::Tensor forward(const torch::Tensor& code, const torch::Tensor& enc);
  // Plain evaluation: input (N, C + E) = [codes, encoding] -> (N, output_dim).
  torch::Tensor forward_flat(const torch::Tensor& input);

  const FieldConfig& config() const { return config_; }
  // Precision of the hidden layers' matrix products: kFloat32 (default) or kBFloat16 (weights
  // and activations cast per call; parameters, gradients and the output layer stay float32).
  void set_compute_type(torch::ScalarType t) { compute_ = t; }
  torch::ScalarType compute_type() const { return compute_; }
  // Layer l's weight with weight norm folded in (out, in), and its bias. `dtype` kDouble folds
  // in double precision (the dictionary's SVD wants the exact weight).
  torch::Tensor weight(int64_t l, torch::ScalarType dtype = torch::kFloat32) const;
  torch::Tensor bias(int64_t l) const;

 private:
  torch::Tensor apply_output(const torch::Tensor& y) const;
  FieldConfig config_;
  torch::ScalarType compute_ = torch::kFloat32;
  std::vector<WeightNormLinear> wn_;    // hidden layers when weight_norm
  std::vector<torch::nn::Linear> lin_;  // hidden layers without weight norm, and the output layer
};
TORCH_MODULE(FieldMLP);

// A trained field as stored in a dnf.shape-field / dnf.motion-field file.
struct Field {
  FieldConfig config;
  FieldMLP net{nullptr};
  torch::Tensor codes;         // shape: (I, Ls); motion: (I, F, Lm)
  torch::Tensor shape_codes;   // motion only: (I, Ls)
  std::vector<std::string> names;  // (I) sequence names
  std::vector<float> loss;     // per epoch
};

// `t` in precision `ct` (itself when it already is): the per-call cast of the compute types.
inline torch::Tensor cast_to(const torch::Tensor& t, torch::ScalarType ct) { return t.scalar_type() == ct ? t : t.to(ct); }

// "fp32" -> kFloat32, "bf16" -> kBFloat16, "auto" -> kBFloat16 on a device with native bf16
// matrix products (CPU: AVX512-BF16/AMX; GPU: compute capability 8.0+), else kFloat32.
// UsageError for anything else.
torch::ScalarType compute_type_for(const std::string& precision, torch::Device device);

// Writes the field (formats::write_field_file) into `w` (the caller commits).
void write_field(h5::Writer& w, const Field& f);
// Reads and checks a field file of the given kind ("shape", "motion" or "" for either);
// InputError on any missing dataset, wrong shape or a file of another format.
Field read_field(const std::string& path, const std::string& kind = "");

}  // namespace dnf::nn
