// Flat parameter buffers (see flat_parameters.hpp).
#include "common/nn/flat_parameters.hpp"

#include "common/io/error.hpp"

namespace dnf::nn {

namespace {
torch::Tensor slice_of(const torch::Tensor& buffer, int64_t offset, const torch::Tensor& like) {
  return buffer.narrow(0, offset, like.numel()).view(like.sizes());
}
}  // namespace

FlatParameters::FlatParameters(const std::vector<std::vector<torch::Tensor>>& groups) {
  for (size_t g = 0; g < groups.size(); ++g) {
    int64_t total = 0;
    torch::TensorOptions options = torch::TensorOptions().dtype(torch::kFloat32);
    for (size_t i = 0; i < groups[g].size(); ++i) {
      const torch::Tensor& p = groups[g][i];
      if (i == 0) options = p.options();
      else if (p.scalar_type() != options.dtype().toScalarType() || p.device() != options.device())
        throw Failure("internal error: flat parameter group " + std::to_string(g) + " mixes dtypes or devices");
      slots_.push_back({p, g, total});
      total += p.numel();
    }
    torch::Tensor buffer = torch::empty({total}, options.requires_grad(false));
    buffer.requires_grad_(true);
    buffer.mutable_grad() = torch::zeros({total}, options.requires_grad(false));
    buffers_.push_back(buffer);
  }
  gather();
}

void FlatParameters::gather() {
  torch::NoGradGuard no_grad;
  for (Slot& s : slots_) {
    const torch::Tensor& buffer = buffers_[s.group];
    torch::Tensor view = slice_of(buffer, s.offset, s.param);
    if (s.param.data_ptr() != view.data_ptr() || !s.param.is_alias_of(buffer)) {
      view.copy_(s.param);
      s.param.set_(view);
    }
    torch::Tensor grad_view = slice_of(buffer.grad(), s.offset, s.param);
    const torch::Tensor& grad = s.param.grad();
    if (!grad.defined() || !grad.is_alias_of(buffer.grad()) || grad.data_ptr() != grad_view.data_ptr()) {
      if (grad.defined()) grad_view.copy_(grad);
      else grad_view.zero_();
      s.param.mutable_grad() = grad_view;
    }
  }
}

bool FlatParameters::gathered() const {
  for (const Slot& s : slots_) {
    const torch::Tensor& buffer = buffers_[s.group];
    if (!s.param.is_alias_of(buffer) || s.param.data_ptr() != slice_of(buffer, s.offset, s.param).data_ptr()) return false;
    const torch::Tensor& grad = s.param.grad();
    if (!grad.defined() || !grad.is_alias_of(buffer.grad()) ||
        grad.data_ptr() != slice_of(buffer.grad(), s.offset, s.param).data_ptr())
      return false;
  }
  return true;
}

}  // namespace dnf::nn
