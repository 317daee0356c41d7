// Field MLP and field files (see field.hpp).
#include "common/nn/field.hpp"

#include "common/formats/field_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/device.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::nn {

namespace F = torch::nn::functional;

WeightNormLinearImpl::WeightNormLinearImpl(int64_t in, int64_t out) {
  torch::nn::Linear init(in, out);  // torch's default (Kaiming-uniform) initialisation
  weight_v = register_parameter("weight_v", init->weight.detach().clone());
  weight_g = register_parameter("weight_g", init->weight.detach().norm(2, 1));
  bias = register_parameter("bias", init->bias.detach().clone());
}

torch::Tensor WeightNormLinearImpl::weight() const {
  return weight_v * (weight_g / weight_v.norm(2, 1)).unsqueeze(1);
}

FieldMLPImpl::FieldMLPImpl(const FieldConfig& config) : config_(config) {
  config_.validate("field network");
  for (int64_t l = 0; l < config_.num_layers(); ++l) {
    const std::string name = "layer" + std::to_string(l);
    const int64_t in = config_.layer_in(l), out = config_.layer_out(l);
    if (l < config_.depth && config_.weight_norm) {
      wn_.push_back(register_module(name, WeightNormLinear(in, out)));
      lin_.emplace_back(nullptr);
    } else {
      lin_.push_back(register_module(name, torch::nn::Linear(in, out)));
      wn_.emplace_back(nullptr);
    }
  }
}

torch::Tensor FieldMLPImpl::weight(int64_t l, torch::ScalarType dtype) const {
  if (!wn_.at(l)) return lin_.at(l)->weight.to(dtype);
  const torch::Tensor v = wn_[l]->weight_v.to(dtype), g = wn_[l]->weight_g.to(dtype);
  return v * (g / v.norm(2, 1)).unsqueeze(1);
}
torch::Tensor FieldMLPImpl::bias(int64_t l) const { return wn_.at(l) ? wn_[l]->bias : lin_.at(l)->bias; }

torch::Tensor FieldMLPImpl::apply_output(const torch::Tensor& y) const {
  return config_.output == "tanh" ? torch::tanh(y) : y;
}

torch::ScalarType compute_type_for(const std::string& precision, torch::Device device) {
  if (precision == "fp32") return torch::kFloat32;
  if (precision == "bf16") return torch::kBFloat16;
  if (precision == "auto") return device_has_bf16(device) ? torch::kBFloat16 : torch::kFloat32;
  throw UsageError("precision must be fp32, bf16 or auto (got " + precision + ")");
}

torch::Tensor FieldMLPImpl::forward(const torch::Tensor& code_in, const torch::Tensor& enc_in) {
  const int64_t C = config_.code_dim();
  const auto ct = compute_;
  auto cast = [ct](const torch::Tensor& t) { return cast_to(t, ct); };
  const torch::Tensor code = cast(code_in), enc = cast(enc_in);
  TORCH_CHECK(code.dim() == 3 && code.size(2) == C, "FieldMLP: code must be (B, G, ", C, ")");
  TORCH_CHECK(enc.dim() == 3 && enc.size(2) == config_.encoding_dim() && enc.size(0) == code.size(0),
              "FieldMLP: enc must be (B, P, ", config_.encoding_dim(), ")");
  // The part of a layer that sees [code, enc]: (B, G, 1, out) + (B, 1, P, out).
  auto input_part = [&](const torch::Tensor& W, int64_t col, const torch::Tensor& b) {
    torch::Tensor wc = W.narrow(1, col, C), we = W.narrow(1, col + C, config_.encoding_dim());
    torch::Tensor hc = F::linear(code, wc, b).unsqueeze(2);
    torch::Tensor he = F::linear(enc, we).unsqueeze(1);
    return hc + he;
  };
  torch::Tensor h;
  for (int64_t l = 0; l < config_.num_layers(); ++l) {
    if (l == config_.depth) {  // the output layer in float32: cheap, and keeps the output precise
      h = F::linear(h.to(torch::kFloat32), weight(l), bias(l));
      break;
    }
    const torch::Tensor W = cast(weight(l)), b = cast(bias(l));
    if (l == 0) {
      h = input_part(W, 0, b);
    } else if (config_.has_skip() && l == config_.skip_layer) {
      const int64_t hw = config_.width - config_.input_dim();
      h = F::linear(h, W.narrow(1, 0, hw)) + input_part(W, hw, b);
    } else {
      h = F::linear(h, W, b);
    }
    if (l < config_.depth) h = torch::relu(h);
  }
  return apply_output(h);
}

torch::Tensor FieldMLPImpl::forward_flat(const torch::Tensor& input) {
  TORCH_CHECK(input.dim() == 2 && input.size(1) == config_.input_dim(), "FieldMLP: input must be (N, ",
              config_.input_dim(), ")");
  torch::Tensor h = input;
  for (int64_t l = 0; l < config_.num_layers(); ++l) {
    if (l > 0 && config_.has_skip() && l == config_.skip_layer) h = torch::cat({h, input}, 1);
    h = F::linear(h, weight(l), bias(l));
    if (l < config_.depth) h = torch::relu(h);
  }
  return apply_output(h);
}

void write_field(h5::Writer& w, const Field& f) {
  formats::FieldFile ff;
  ff.config = f.config;
  for (int64_t l = 0; l < f.config.num_layers(); ++l) {
    formats::FieldLayer L;
    const auto params = module_arrays(*f.net->named_children()["layer" + std::to_string(l)]);
    L.weight_norm = params.count("weight_v") > 0;
    L.weight = params.at(L.weight_norm ? "weight_v" : "weight");
    if (L.weight_norm) L.g = params.at("weight_g");
    L.bias = params.at("bias");
    ff.layers.push_back(std::move(L));
  }
  ff.codes = to_array(f.codes);
  if (f.config.kind == "motion") ff.shape_codes = to_array(f.shape_codes);
  ff.names = f.names;
  ff.loss = f.loss;
  formats::write_field_file(w, ff);
}

Field read_field(const std::string& path, const std::string& kind) {
  const formats::FieldFile ff = formats::read_field_file(path, kind);
  Field f;
  f.config = ff.config;
  f.net = FieldMLP(f.config);
  for (int64_t l = 0; l < f.config.num_layers(); ++l) {
    const formats::FieldLayer& L = ff.layers[l];
    auto layer = f.net->named_children()["layer" + std::to_string(l)];
    const bool want_wn = l < f.config.depth && f.config.weight_norm;
    if (L.weight_norm != want_wn)
      throw InputError("layer " + std::to_string(l) + (want_wn ? " lacks" : " has") + " weight normalisation",
                       path + ": network/layer" + std::to_string(l));
    ArrayMap arrays{{want_wn ? "weight_v" : "weight", L.weight}, {"bias", L.bias}};
    if (want_wn) arrays["weight_g"] = L.g;
    load_module(*layer, arrays, path + ": network/layer" + std::to_string(l));
  }
  f.names = ff.names;
  f.codes = to_tensor(ff.codes);
  if (f.config.kind == "motion") f.shape_codes = to_tensor(ff.shape_codes);
  f.loss = ff.loss;
  return f;
}

}  // namespace dnf::nn
