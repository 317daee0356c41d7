// The positional encoding of docs/stages.md, fit-shape: x (3 values) -> [pi x, sin(f pi x), cos(f pi x) for
// f = 1, 2, 4, ..., 2^(F-1)] = 3 + 6F values; per frequency the 3 sines, then the 3 cosines.
#pragma once
#include <torch/torch.h>

namespace dnf::nn {

inline int64_t encoding_dim(int64_t frequencies) { return 3 + 6 * frequencies; }

// x: (..., 3) -> (..., 3 + 6F), same dtype and device.
torch::Tensor positional_encoding(const torch::Tensor& x, int64_t frequencies);

}  // namespace dnf::nn
