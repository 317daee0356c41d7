// The dictionary network (docs/formats.md "Dictionaries"): every linear layer of a trained field factorised by SVD,
// truncated to k_l components (U_l, V_l^T, bias frozen and shared), extended by a shared
// trainable residual R^u_l R^v_l of rank r, and driven per instance by coefficient vectors
// (sigma_l, rho_l) used through exp():
//   y = U_l (e^sigma_l * V_l^T h) + b_l + R^u_l (e^rho_l * R^v_l h).
#pragma once
#include <string>
#include <vector>

#include <torch/torch.h>

#include "common/dictionary/evaluate.hpp"
#include "common/formats/dictionary_file.hpp"
#include "common/formats/token_layout.hpp"
#include "common/nn/field.hpp"

namespace dnf::dictionary {

using formats::FieldConfig;
using formats::LayerShape;
using formats::TokenLayout;

// Multiply-adds per instance of one pass over P points through all layers.
double path_cost(const std::vector<LayerShape>& shapes, const std::vector<int64_t>& ranks, int64_t r,
                 int64_t points, EvalPath path);
// The cheaper of the two for P points per instance (kAuto resolved).
EvalPath choose_path(const std::vector<LayerShape>& shapes, const std::vector<int64_t>& ranks, int64_t r,
                     int64_t points);

class DictionaryLayerImpl : public torch::nn::Module {
 public:
  DictionaryLayerImpl(int64_t out, int64_t in, int64_t k, int64_t r);
  // h (B, P, in), sigma (B, k), rho (B, r) -> (B, P, out). `ct`: the precision of the products
  // (the factors and h are cast per call; the factors themselves stay float32).
  torch::Tensor forward_factorised(const torch::Tensor& h, const torch::Tensor& sigma, const torch::Tensor& rho,
                                   torch::ScalarType ct = torch::kFloat32);
  // The per-instance weight W_i = U diag(e^sigma) V^T + R^u diag(e^rho) R^v: (B, out, in).
  torch::Tensor compose(const torch::Tensor& sigma, const torch::Tensor& rho);
  // h (B, P, in), W (B, out, in) -> (B, P, out), the product in `ct`.
  torch::Tensor forward_composed(const torch::Tensor& h, const torch::Tensor& w, torch::ScalarType ct = torch::kFloat32);

  int64_t out, in, k, r;
  torch::Tensor U, Vt, bias;  // buffers (frozen): (out, k), (k, in), (out)
  torch::Tensor Ru, Rv;       // parameters (shared, trained): (out, r), (r, in)
};
TORCH_MODULE(DictionaryLayer);

class DictionaryNetworkImpl : public torch::nn::Module {
 public:
  // Layers of the right shapes with zero weights (to be filled, e.g. from a file).
  DictionaryNetworkImpl(const FieldConfig& config, int64_t k, int64_t r);
  // From a trained field (nn's FieldMLP): SVD of every layer's weight (weight norm folded in, in
  // double), truncation, residual init N(0, std^2) (std 0: an exactly zero residual). The
  // initial coefficients (initial_coefficients()): sigma = log s (the fine-tune starts at the
  // truncated field), rho = 0.
  DictionaryNetworkImpl(const nn::FieldMLP& field, int64_t k, int64_t r, double residual_std);

  const FieldConfig& config() const { return config_; }
  int64_t k() const { return k_; }
  int64_t r() const { return r_; }
  const std::vector<int64_t>& ranks() const { return ranks_; }
  // Precision of the hidden layers' products, as nn's field (nn::FieldMLP::set_compute_type):
  // kFloat32 (default) or kBFloat16; the composed weights, the factors, the coefficients, their
  // gradients and the output layer stay float32.
  void set_compute_type(torch::ScalarType t) { compute_ = t; }
  torch::ScalarType compute_type() const { return compute_; }
  TokenLayout token_layout() const { return formats::token_layout(config_, k_, r_); }
  int64_t coeff_dim() const;  // sum over layers of k_l + r
  // (coeff_dim) [log s_0 (k_0), rho_0 = 0 (r) | ...]; only set by the field constructor.
  const torch::Tensor& initial_coefficients() const { return init_coeffs_; }
  // sum_l ||U_l^T R^u_l||_F^2 + ||V_l^T R^v_l^T||_F^2: how much of the residual lies in the kept
  // SVD subspace (the orthogonality penalty svd_reg weighs; 0 when r = 0).
  torch::Tensor residual_overlap() const;
  // Per layer: fraction of sum(s^2) kept by the truncation (1 when built from a file).
  const std::vector<double>& energy() const { return energy_; }
  DictionaryLayer layer(size_t l) const { return layers_.at(l); }

  // codes (B, C): the network's code input ([z_s] or [z_s, z_m]); coeffs (B, coeff_dim);
  // x (B, P, 3) -> (B, P, output_dim) after tanh / offset.
  torch::Tensor forward(const torch::Tensor& codes, const torch::Tensor& coeffs, const torch::Tensor& x,
                        EvalPath path = EvalPath::kAuto);
  // Composed weights of every layer for given coefficients (B, coeff_dim): (B, out_l, in_l) each.
  std::vector<torch::Tensor> compose_all(const torch::Tensor& coeffs);
  // Forward with weights from compose_all (the per-instance fast path, reused across chunks).
  torch::Tensor forward_composed(const torch::Tensor& codes, const std::vector<torch::Tensor>& w,
                                 const torch::Tensor& x);

  // The layers as stored (formats::DictionaryLayer), and back (shapes checked by the reader).
  std::vector<formats::DictionaryLayer> layers() const;
  void load(const std::vector<formats::DictionaryLayer>& layers);

 private:
  void make_layers();
  torch::Tensor input_of(const torch::Tensor& codes, const torch::Tensor& x) const;
  torch::Tensor finish(const torch::Tensor& out, const torch::Tensor& x) const;
  // Layer l's precision (compute_ for the hidden layers, float32 for the output layer) and its
  // input: h, with the network input appended at the skip layer, in that precision.
  torch::ScalarType layer_type(int64_t l) const;
  torch::Tensor layer_input(const torch::Tensor& h, const torch::Tensor& input, int64_t l) const;

  FieldConfig config_;
  int64_t k_, r_;
  torch::ScalarType compute_ = torch::kFloat32;
  std::vector<int64_t> ranks_;
  std::vector<DictionaryLayer> layers_;
  torch::Tensor init_coeffs_;
  std::vector<double> energy_;
};
TORCH_MODULE(DictionaryNetwork);

}  // namespace dnf::dictionary
