// Tensors and whole torch modules in our HDF5 files: one dataset per tensor, module parameters
// and buffers under their module path with '.' -> '/' (STYLE.md "Files"), h5py-readable.
#pragma once
#include <string>

#include <torch/torch.h>

#include "common/io/h5.hpp"

namespace dnf::nn {

// "layer0.weight_v" -> "layer0/weight_v".
std::string h5_path(const std::string& torch_name);

// Writes `t` as float32 (floating tensors) or int64 (integer/bool tensors), moved to the CPU
// and made contiguous; a 0-d tensor is stored with shape [1].
void write_tensor(h5::Writer& w, const std::string& name, const torch::Tensor& t);

// Reads a float32 dataset as a CPU float32 tensor. `expected` as in h5::Reader (-1 = any
// extent, empty = any shape); a wrong dtype or shape throws InputError naming file and dataset.
torch::Tensor read_tensor(const h5::Reader& r, const std::string& name, const h5::Shape& expected = {});

// Every parameter and buffer of `m` (named_parameters()/named_buffers(), recursive) as
// `<prefix>/<path>`; prefix "" writes at the root.
void write_module(h5::Writer& w, const std::string& prefix, const torch::nn::Module& m);

// Copies `<prefix>/<path>` into each parameter and buffer of `m` (in place, keeping device and
// dtype; no autograd). Every name must exist with the module's exact shape: a missing dataset
// or wrong shape throws InputError naming the file and the dataset.
void read_module(const h5::Reader& r, const std::string& prefix, torch::nn::Module& m);

}  // namespace dnf::nn
