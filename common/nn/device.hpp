// Where libtorch work runs and with how many threads: one place so every training program
// (fit-shape, fit-motion, svd-compress, train-*, sample) behaves the same.
#pragma once
#include <string>

#include <torch/torch.h>

#include "common/cli/program.hpp"
#include "common/nn/options.hpp"

namespace dnf::nn {

// "auto" (CUDA when available, else CPU), "cpu", "cuda" or "cuda:N".
// Throws UsageError for anything else or for CUDA when this libtorch has no usable GPU.
torch::Device select_device(const std::string& spec);

// Threads for libtorch work. Intra-op torch parallelism is set to 1 (our batches are large
// matrix products; splitting elementwise ops costs more than it gains on 2 cores and keeps
// results independent of torch's scheduling); the BLAS (OpenBLAS) gets `threads` workers,
// 0 = all cores (std::thread::hardware_concurrency). Deterministic for a fixed thread count.
void configure_threads(int threads);

// add_device_option(prog, spec) (--device) is in options.hpp.

}  // namespace dnf::nn
