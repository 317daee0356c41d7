// Tensor and module (de)serialisation to HDF5 (see tensor_io.hpp).
#include "common/nn/tensor_io.hpp"

#include "common/io/error.hpp"

namespace dnf::nn {
namespace {

std::string join(const std::string& prefix, const std::string& name) {
  if (prefix.empty() || prefix == "/") return h5_path(name);
  std::string p = prefix;
  while (!p.empty() && p.back() == '/') p.pop_back();
  return p + "/" + h5_path(name);
}

h5::Shape shape_of(const torch::Tensor& t) {
  h5::Shape s(t.sizes().begin(), t.sizes().end());
  if (s.empty()) s.push_back(1);
  return s;
}

void copy_into(const h5::Reader& r, const std::string& name, torch::Tensor& dst) {
  if (!r.has(name)) throw InputError("missing dataset " + name, r.path() + ": " + name);
  const h5::Shape want = shape_of(dst);
  torch::Tensor src;
  if (dst.is_floating_point()) {
    src = read_tensor(r, name, want);
  } else {
    auto a = r.read_i64(name, want);
    src = torch::from_blob(a.data.data(), {static_cast<int64_t>(a.data.size())}, torch::kInt64).clone();
  }
  torch::NoGradGuard no_grad;
  dst.copy_(src.reshape(dst.sizes()).to(dst.device(), dst.scalar_type()));
}

}  // namespace

std::string h5_path(const std::string& torch_name) {
  std::string s = torch_name;
  for (char& c : s)
    if (c == '.') c = '/';
  return s;
}

void write_tensor(h5::Writer& w, const std::string& name, const torch::Tensor& t) {
  const h5::Shape shape = shape_of(t);
  if (t.is_floating_point()) {
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    w.write(name, c.data_ptr<float>(), shape);
  } else {
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kInt64).contiguous();
    w.write(name, c.data_ptr<int64_t>(), shape);
  }
}

torch::Tensor read_tensor(const h5::Reader& r, const std::string& name, const h5::Shape& expected) {
  if (!r.has(name)) throw InputError("missing dataset " + name, r.path() + ": " + name);
  h5::Array<float> a = r.read_f32(name, expected);
  std::vector<int64_t> sizes(a.shape.begin(), a.shape.end());
  return torch::from_blob(a.data.data(), sizes, torch::kFloat32).clone();
}

void write_module(h5::Writer& w, const std::string& prefix, const torch::nn::Module& m) {
  for (const auto& p : m.named_parameters(true)) write_tensor(w, join(prefix, p.key()), p.value());
  for (const auto& b : m.named_buffers(true)) write_tensor(w, join(prefix, b.key()), b.value());
}

void read_module(const h5::Reader& r, const std::string& prefix, torch::nn::Module& m) {
  for (auto& p : m.named_parameters(true)) copy_into(r, join(prefix, p.key()), p.value());
  for (auto& b : m.named_buffers(true)) copy_into(r, join(prefix, b.key()), b.value());
}

}  // namespace dnf::nn
