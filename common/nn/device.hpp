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

// Threads for libtorch work: `threads` cores, 0 = all (std::thread::hardware_concurrency, shared
// among the ranks of a node). They go to the library that does the products of the precision in
// use (use_threads_for): float32 products run in the BLAS (OpenBLAS), which gets the cores while
// libtorch's own ops stay on one thread (splitting elementwise ops costs more than it gains on 2
// cores); bfloat16 products run in oneDNN on libtorch's threads, which then get the cores while
// the BLAS keeps one. Never both: each pool spins waiting for work and they would take the
// cores from each other (train-motion at 2 + 2 threads took twice as long). configure_threads
// starts in the float32 arrangement. Deterministic for a fixed thread count and precision.
void configure_threads(int threads);
// Arranges the configured threads for products of `compute` on `device` (CPU only; a CUDA
// device's host side keeps the float32 arrangement).
void use_threads_for(torch::ScalarType compute, torch::Device device);

// What a device can hold and did hold: total memory and the peak allocated by this process in
// bytes (CUDA: the caching allocator's figures; CPU: 0 total and the peak resident size).
double device_total_memory(torch::Device device);
double device_peak_memory(torch::Device device);
// Whether the device has native bfloat16 matrix products (CPU: AVX512-BF16/AMX; CUDA: compute
// capability 8.0 or newer).
bool device_has_bf16(torch::Device device);

// add_device_option(prog, spec) (--device) is in options.hpp.

}  // namespace dnf::nn
