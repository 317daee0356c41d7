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

// What a device can hold and did hold: total memory and the peak allocated by this process in
// bytes (CUDA: the caching allocator's figures; CPU: 0 total and the peak resident size).
double device_total_memory(torch::Device device);
double device_peak_memory(torch::Device device);
// Whether the device has native bfloat16 matrix products (CPU: AVX512-BF16/AMX; CUDA: compute
// capability 8.0 or newer).
bool device_has_bf16(torch::Device device);

// add_device_option(prog, spec) (--device) is in options.hpp.

}  // namespace dnf::nn
