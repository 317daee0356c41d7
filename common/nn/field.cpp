// Field MLP and field files (see field.hpp).
#include "common/nn/field.hpp"

#include "common/io/error.hpp"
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

torch::Tensor FieldMLPImpl::weight(int64_t l) const {
  return wn_.at(l) ? wn_[l]->weight() : lin_.at(l)->weight;
}
torch::Tensor FieldMLPImpl::bias(int64_t l) const { return wn_.at(l) ? wn_[l]->bias : lin_.at(l)->bias; }

torch::Tensor FieldMLPImpl::apply_output(const torch::Tensor& y) const {
  return config_.output == "tanh" ? torch::tanh(y) : y;
}

torch::ScalarType compute_type_for(const std::string& precision, torch::Device device) {
  if (precision == "fp32") return torch::kFloat32;
  if (precision == "bf16") return torch::kBFloat16;
  if (precision == "auto") {
    if (!device.is_cpu()) return torch::kFloat32;
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512bf16") ? torch::kBFloat16 : torch::kFloat32;
  }
  throw UsageError("precision must be fp32, bf16 or auto (got " + precision + ")");
}

torch::Tensor FieldMLPImpl::forward(const torch::Tensor& code_in, const torch::Tensor& enc_in) {
  const int64_t C = config_.code_dim();
  const auto ct = compute_;
  auto cast = [ct](const torch::Tensor& t) { return t.scalar_type() == ct ? t : t.to(ct); };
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
  w.set_attr("network", f.config.to_json());
  write_module(w, "network", *f.net);
  write_tensor(w, "codes", f.codes);
  if (f.config.kind == "motion") write_tensor(w, "shape_codes", f.shape_codes);
  w.write_strings("names", f.names);
  w.write("loss", f.loss);
}

Field read_field(const std::string& path, const std::string& kind) {
  h5::Reader r(path);
  r.expect_format(field_format(kind), 1);
  Field f;
  nlohmann::json net = r.attr("", "network");
  if (net.is_string()) net = nlohmann::json::parse(net.get<std::string>());
  f.config = FieldConfig::from_json(net, path + ": network");
  if (f.config.kind != kind) throw InputError("field network is a " + f.config.kind + " field, expected " + kind, path);
  f.net = FieldMLP(f.config);
  read_module(r, "network", *f.net);
  f.names = r.read_strings("names");
  const int64_t I = static_cast<int64_t>(f.names.size());
  if (kind == "shape") {
    f.codes = read_tensor(r, "codes", {I, f.config.code_dims.at(0)});
  } else {
    if (f.config.code_dims.size() != 2) throw InputError("motion field needs code_dims [Ls, Lm]", path);
    f.codes = read_tensor(r, "codes", {I, -1, f.config.code_dims[1]});
    f.shape_codes = read_tensor(r, "shape_codes", {I, f.config.code_dims[0]});
  }
  if (r.has("loss")) f.loss = r.read_f32("loss", {-1}).data;
  return f;
}

}  // namespace dnf::nn
