// Tensors and whole torch modules to and from the plain arrays of the format owners
// (common/formats): float32 CPU copies, parameters and buffers named by module path with '/'
// separators ("layer0/weight_v"), so the files stay h5py-readable (STYLE.md "Files").
#pragma once
#include <map>
#include <string>

#include <torch/torch.h>

#include "common/io/h5.hpp"

namespace dnf::nn {

using ArrayMap = std::map<std::string, h5::Array<float>>;

// "layer0.weight_v" -> "layer0/weight_v".
std::string h5_path(const std::string& torch_name);

// A float32, contiguous CPU copy (a 0-d tensor becomes shape [1]).
h5::Array<float> to_array(const torch::Tensor& t);
// A CPU float32 tensor of the array's shape (copied).
torch::Tensor to_tensor(const h5::Array<float>& a);

// Every parameter and buffer of `m` (recursive) under its path.
ArrayMap module_arrays(const torch::nn::Module& m);
// Copies each parameter and buffer of `m` from `arrays` (in place, keeping device and dtype; no
// autograd). A missing name or a wrong shape throws InputError naming `where` and the name.
void load_module(torch::nn::Module& m, const ArrayMap& arrays, const std::string& where);

// Values in the module's parameters (what the optimiser holds state for).
int64_t parameter_count(const torch::nn::Module& m);

}  // namespace dnf::nn
