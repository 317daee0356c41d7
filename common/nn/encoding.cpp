// Positional encoding (see encoding.hpp).
#include "common/nn/encoding.hpp"

#include <cmath>

namespace dnf::nn {

torch::Tensor positional_encoding(const torch::Tensor& x, int64_t frequencies) {
  TORCH_CHECK(x.size(-1) == 3, "positional_encoding: last dimension must be 3");
  const torch::Tensor px = x * M_PI;
  if (frequencies == 0) return px;
  // f * pi for f = 1, 2, 4, ...: (F, 1)
  const torch::Tensor f = torch::pow(2.0, torch::arange(frequencies, x.options())).mul_(M_PI).unsqueeze(-1);
  const torch::Tensor xf = x.unsqueeze(-2) * f;                              // (..., F, 3)
  const torch::Tensor sc = torch::stack({torch::sin(xf), torch::cos(xf)}, -2);  // (..., F, 2, 3)
  auto sizes = x.sizes().vec();
  sizes.back() = 6 * frequencies;
  return torch::cat({px, sc.reshape(sizes)}, -1);
}

}  // namespace dnf::nn
