// Flat parameter buffers (see flat_parameters.hpp).
#include "common/nn/flat_parameters.hpp"

#include "common/io/error.hpp"

namespace dnf::nn {

namespace {
torch::Tensor slice_of(const torch::Tensor& buffer, int64_t offset, const torch::Tensor& like) {
  return buffer.narrow(0, offset, like.numel()).view(like.sizes());
}
}  // namespace

FlatParameters::FlatParameters(const std::vector<std::vector<torch::Tensor>>& groups, int64_t buffer_elements) {
  for (size_t g = 0; g < groups.size(); ++g) {
    groups_.emplace_back();
    size_t i = 0;
    while (i < groups[g].size()) {
      // The next buffer: parameters from i while they fit (at least one).
      const torch::TensorOptions options = groups[g][i].options().requires_grad(false);
      int64_t total = 0;
      const size_t first = slots_.size();
      do {
        const torch::Tensor& p = groups[g][i];
        if (p.scalar_type() != options.dtype().toScalarType() || p.device() != options.device())
          throw Failure("internal error: flat parameter group " + std::to_string(g) + " mixes dtypes or devices");
        slots_.push_back({p, torch::Tensor(), total});
        total += p.numel();
        ++i;
      } while (i < groups[g].size() && total + groups[g][i].numel() <= buffer_elements);
      torch::Tensor buffer = torch::empty({total}, options);
      buffer.requires_grad_(true);
      buffer.mutable_grad() = torch::zeros({total}, options);
      for (size_t k = first; k < slots_.size(); ++k) slots_[k].buffer = buffer;
      groups_.back().push_back(buffer);
    }
  }
  gather();
}

std::vector<torch::Tensor> FlatParameters::all_buffers() const {
  std::vector<torch::Tensor> all;
  for (const auto& g : groups_) all.insert(all.end(), g.begin(), g.end());
  return all;
}

void FlatParameters::gather() {
  torch::NoGradGuard no_grad;
  for (Slot& s : slots_) {
    const torch::Tensor& buffer = s.buffer;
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
    const torch::Tensor& buffer = s.buffer;
    if (!s.param.is_alias_of(buffer) || s.param.data_ptr() != slice_of(buffer, s.offset, s.param).data_ptr()) return false;
    const torch::Tensor& grad = s.param.grad();
    if (!grad.defined() || !grad.is_alias_of(buffer.grad()) ||
        grad.data_ptr() != slice_of(buffer.grad(), s.offset, s.param).data_ptr())
      return false;
  }
  return true;
}

}  // namespace dnf::nn
