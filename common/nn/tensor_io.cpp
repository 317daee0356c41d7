// Tensor <-> array conversions (see tensor_io.hpp).
#include "common/nn/tensor_io.hpp"

#include <cstring>

#include "common/io/error.hpp"

namespace dnf::nn {

std::string h5_path(const std::string& torch_name) {
  std::string s = torch_name;
  for (char& c : s)
    if (c == '.') c = '/';
  return s;
}

h5::Array<float> to_array(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  h5::Array<float> a;
  a.shape.assign(c.sizes().begin(), c.sizes().end());
  if (a.shape.empty()) a.shape.push_back(1);
  a.data.resize(static_cast<size_t>(c.numel()));
  if (c.numel() > 0) std::memcpy(a.data.data(), c.data_ptr<float>(), a.data.size() * sizeof(float));
  return a;
}

torch::Tensor to_tensor(const h5::Array<float>& a) {
  std::vector<int64_t> sizes(a.shape.begin(), a.shape.end());
  return torch::from_blob(const_cast<float*>(a.data.data()), sizes, torch::kFloat32).clone();
}

ArrayMap module_arrays(const torch::nn::Module& m) {
  ArrayMap out;
  for (const auto& p : m.named_parameters(true)) out[h5_path(p.key())] = to_array(p.value());
  for (const auto& b : m.named_buffers(true)) out[h5_path(b.key())] = to_array(b.value());
  return out;
}

namespace {
void copy_into(const ArrayMap& arrays, const std::string& name, torch::Tensor& dst, const std::string& where) {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw InputError("missing parameter " + name, where);
  h5::Shape want(dst.sizes().begin(), dst.sizes().end());
  if (want.empty()) want.push_back(1);
  if (it->second.shape != want)
    throw InputError("parameter " + name + " has shape " + h5::shape_string(it->second.shape) + ", expected " +
                         h5::shape_string(want),
                     where);
  torch::NoGradGuard no_grad;
  dst.copy_(to_tensor(it->second).reshape(dst.sizes()).to(dst.device(), dst.scalar_type()));
}
}  // namespace

void load_module(torch::nn::Module& m, const ArrayMap& arrays, const std::string& where) {
  for (auto& p : m.named_parameters(true)) copy_into(arrays, h5_path(p.key()), p.value(), where);
  for (auto& b : m.named_buffers(true)) copy_into(arrays, h5_path(b.key()), b.value(), where);
}

int64_t parameter_count(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

}  // namespace dnf::nn
