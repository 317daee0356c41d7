// Dictionary network: SVD factorisation of a trained field, residual expansion and the two
// evaluation paths (see network.hpp).
#include "common/dictionary/network.hpp"

#include <cmath>

#include "common/io/error.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::dictionary {

namespace {

torch::Tensor network_input(const FieldConfig& c, const torch::Tensor& codes, const torch::Tensor& x) {
  const int64_t B = x.size(0), P = x.size(1);
  return torch::cat({codes.unsqueeze(1).expand({B, P, codes.size(1)}), nn::positional_encoding(x, c.frequencies)}, -1);
}

torch::Tensor output_of(const FieldConfig& c, const torch::Tensor& out, const torch::Tensor& x) {
  return c.output == "tanh" ? torch::tanh(out) : x + out;
}

void check_inputs(const FieldConfig& c, const torch::Tensor& codes, const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 3 && x.size(2) == 3, "points must be (B, P, 3)");
  TORCH_CHECK(codes.dim() == 2 && codes.size(0) == x.size(0) && codes.size(1) == c.code_dim(),
              "codes must be (B, ", c.code_dim(), ")");
}

}  // namespace

double path_cost(const std::vector<LayerShape>& shapes, const std::vector<int64_t>& ranks, int64_t r,
                 int64_t points, EvalPath path) {
  double cost = 0;
  for (size_t l = 0; l < shapes.size(); ++l) {
    const double out = shapes[l].out, in = shapes[l].in, kr = double(ranks[l] + r);
    if (path == EvalPath::kComposed)
      cost += out * in * kr + double(points) * out * in;
    else
      cost += double(points) * kr * (out + in);
  }
  return cost;
}

EvalPath choose_path(const std::vector<LayerShape>& shapes, const std::vector<int64_t>& ranks, int64_t r,
                     int64_t points) {
  return path_cost(shapes, ranks, r, points, EvalPath::kComposed) <
                 path_cost(shapes, ranks, r, points, EvalPath::kFactorised)
             ? EvalPath::kComposed
             : EvalPath::kFactorised;
}

DictionaryLayerImpl::DictionaryLayerImpl(int64_t out_, int64_t in_, int64_t k_, int64_t r_)
    : out(out_), in(in_), k(k_), r(r_) {
  U = register_buffer("U", torch::zeros({out, k}));
  Vt = register_buffer("Vt", torch::zeros({k, in}));
  bias = register_buffer("bias", torch::zeros({out}));
  Ru = register_parameter("Ru", torch::zeros({out, r}));
  Rv = register_parameter("Rv", torch::zeros({r, in}));
}

using nn::cast_to;

torch::Tensor DictionaryLayerImpl::forward_factorised(const torch::Tensor& h_in, const torch::Tensor& sigma,
                                                      const torch::Tensor& rho, torch::ScalarType ct) {
  // (B, P, k) scaled per instance, then back to out: (k + r)(out + in) per point.
  const torch::Tensor h = cast_to(h_in, ct);
  torch::Tensor t = torch::matmul(h, cast_to(Vt, ct).t()) * cast_to(torch::exp(sigma), ct).unsqueeze(1);
  torch::Tensor y = torch::matmul(t, cast_to(U, ct).t()) + cast_to(bias, ct);
  if (r > 0) {
    torch::Tensor s = torch::matmul(h, cast_to(Rv, ct).t()) * cast_to(torch::exp(rho), ct).unsqueeze(1);
    y = y + torch::matmul(s, cast_to(Ru, ct).t());
  }
  return y;
}

torch::Tensor DictionaryLayerImpl::compose(const torch::Tensor& sigma, const torch::Tensor& rho) {
  // (B, out, k) @ (k, in) -> (B, out, in)
  torch::Tensor w = torch::matmul(U.unsqueeze(0) * torch::exp(sigma).unsqueeze(1), Vt);
  if (r > 0) w = w + torch::matmul(Ru.unsqueeze(0) * torch::exp(rho).unsqueeze(1), Rv);
  return w;
}

torch::Tensor DictionaryLayerImpl::forward_composed(const torch::Tensor& h, const torch::Tensor& w,
                                                    torch::ScalarType ct) {
  return torch::baddbmm(cast_to(bias, ct).view({1, 1, out}), cast_to(h, ct), cast_to(w, ct).transpose(1, 2));
}

DictionaryNetworkImpl::DictionaryNetworkImpl(const FieldConfig& config, int64_t k, int64_t r)
    : config_(config), k_(k), r_(r) {
  if (k <= 0) throw UsageError("dictionary rank k must be positive");
  if (r < 0) throw UsageError("residual rank r must not be negative");
  ranks_ = config_.kept_ranks(k_);
  make_layers();
  energy_.assign(layers_.size(), 1.0);
}

void DictionaryNetworkImpl::make_layers() {
  const auto shapes = config_.layer_shapes();
  for (size_t l = 0; l < shapes.size(); ++l)
    layers_.push_back(register_module("layer" + std::to_string(l),
                                      DictionaryLayer(shapes[l].out, shapes[l].in, ranks_[l], r_)));
}

DictionaryNetworkImpl::DictionaryNetworkImpl(const nn::FieldMLP& field, int64_t k, int64_t r, double residual_std)
    : DictionaryNetworkImpl(field->config(), k, r) {
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> init;
  for (size_t l = 0; l < layers_.size(); ++l) {
    auto& L = *layers_[l];
    // SVD in double: the full-rank round trip must reproduce the field to 1e-5.
    const auto [u, s, vh] = torch::linalg_svd(field->weight(int64_t(l), torch::kFloat64).detach().cpu(),
                                              /*full_matrices=*/false);
    const int64_t kl = ranks_[l];
    L.U.copy_(u.narrow(1, 0, kl));
    L.Vt.copy_(vh.narrow(0, 0, kl));
    L.bias.copy_(field->bias(int64_t(l)).detach().cpu());
    const double total = (s * s).sum().item<double>();
    const double kept = (s.narrow(0, 0, kl) * s.narrow(0, 0, kl)).sum().item<double>();
    energy_[l] = total > 0 ? kept / total : 1.0;
    if (residual_std > 0 && r_ > 0) {
      L.Ru.normal_(0.0, residual_std);
      L.Rv.normal_(0.0, residual_std);
    }
    init.push_back(torch::log(s.narrow(0, 0, kl).clamp_min(1e-30)).to(torch::kFloat32));
    init.push_back(torch::zeros({r_}));
  }
  init_coeffs_ = torch::cat(init);
}

int64_t DictionaryNetworkImpl::coeff_dim() const {
  int64_t d = 0;
  for (int64_t kl : ranks_) d += kl + r_;
  return d;
}

torch::Tensor DictionaryNetworkImpl::input_of(const torch::Tensor& codes, const torch::Tensor& x) const {
  check_inputs(config_, codes, x);
  return network_input(config_, codes, x);
}

torch::Tensor DictionaryNetworkImpl::finish(const torch::Tensor& out, const torch::Tensor& x) const {
  return output_of(config_, out, x);
}

torch::ScalarType DictionaryNetworkImpl::layer_type(int64_t l) const {
  // The output layer in float32, as in nn's field: cheap, and keeps the output precise.
  return l < config_.depth ? compute_ : torch::kFloat32;
}

torch::Tensor DictionaryNetworkImpl::layer_input(const torch::Tensor& h, const torch::Tensor& input, int64_t l) const {
  const torch::ScalarType ct = layer_type(l);
  if (config_.has_skip() && l == config_.skip_layer) return torch::cat({cast_to(h, ct), cast_to(input, ct)}, -1);
  return l < config_.depth ? h : h.to(torch::kFloat32);
}

torch::Tensor DictionaryNetworkImpl::forward(const torch::Tensor& codes, const torch::Tensor& coeffs,
                                             const torch::Tensor& x, EvalPath path) {
  TORCH_CHECK(coeffs.dim() == 2 && coeffs.size(0) == x.size(0) && coeffs.size(1) == coeff_dim(),
              "coefficients must be (B, ", coeff_dim(), ")");
  if (path == EvalPath::kAuto) path = choose_path(config_.layer_shapes(), ranks_, r_, x.size(1));
  if (path == EvalPath::kComposed) return forward_composed(codes, compose_all(coeffs), x);
  const torch::Tensor input = input_of(codes, x);
  torch::Tensor h = input;
  int64_t off = 0;
  for (int64_t l = 0; l <= config_.depth; ++l) {
    h = layer_input(h, input, l);
    const int64_t kl = ranks_[l];
    h = layers_[l]->forward_factorised(h, coeffs.narrow(1, off, kl), coeffs.narrow(1, off + kl, r_), layer_type(l));
    off += kl + r_;
    if (l < config_.depth) h = torch::relu(h);
  }
  return finish(h, x);
}

std::vector<torch::Tensor> DictionaryNetworkImpl::compose_all(const torch::Tensor& coeffs) {
  std::vector<torch::Tensor> w;
  int64_t off = 0;
  for (size_t l = 0; l < layers_.size(); ++l) {
    const int64_t kl = ranks_[l];
    w.push_back(layers_[l]->compose(coeffs.narrow(1, off, kl), coeffs.narrow(1, off + kl, r_)));
    off += kl + r_;
  }
  return w;
}

torch::Tensor DictionaryNetworkImpl::forward_composed(const torch::Tensor& codes, const std::vector<torch::Tensor>& w,
                                                      const torch::Tensor& x) {
  const torch::Tensor input = input_of(codes, x);
  torch::Tensor h = input;
  for (int64_t l = 0; l <= config_.depth; ++l) {
    h = layers_[l]->forward_composed(layer_input(h, input, l), w[l], layer_type(l));
    if (l < config_.depth) h = torch::relu(h);
  }
  return finish(h, x);
}

torch::Tensor DictionaryNetworkImpl::residual_overlap() const {
  torch::Tensor total = torch::zeros({}, layers_.empty() ? torch::TensorOptions() : layers_[0]->U.options());
  if (r_ == 0) return total;
  for (const auto& L : layers_)
    total = total + torch::matmul(L->U.t(), L->Ru).pow(2).sum() + torch::matmul(L->Vt, L->Rv.t()).pow(2).sum();
  return total;
}

std::vector<formats::DictionaryLayer> DictionaryNetworkImpl::layers() const {
  std::vector<formats::DictionaryLayer> out;
  for (const auto& L : layers_)
    out.push_back({nn::to_array(L->U), nn::to_array(L->Vt), nn::to_array(L->bias), nn::to_array(L->Ru), nn::to_array(L->Rv)});
  return out;
}

void DictionaryNetworkImpl::load(const std::vector<formats::DictionaryLayer>& layers) {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(layers.size() == layers_.size(), "dictionary: ", layers.size(), " layers for a network of ", layers_.size());
  for (size_t l = 0; l < layers_.size(); ++l) {
    auto& L = *layers_[l];
    const auto& a = layers[l];
    L.U.copy_(nn::to_tensor(a.U));
    L.Vt.copy_(nn::to_tensor(a.Vt));
    L.bias.copy_(nn::to_tensor(a.bias));
    L.Ru.copy_(nn::to_tensor(a.Ru));
    L.Rv.copy_(nn::to_tensor(a.Rv));
  }
}

}  // namespace dnf::dictionary
