// Device selection and thread configuration (see device.hpp).
#include "common/nn/device.hpp"

#include <thread>

#if defined(DNF_WITH_CUDA)
#include <ATen/cuda/CUDAContext.h>
#include <c10/cuda/CUDACachingAllocator.h>
#endif

#include "common/io/error.hpp"
#include "common/nn/microbatch.hpp"
#include "common/nn/ranks.hpp"

// OpenBLAS exports this; weak so we still link against another BLAS.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace dnf::nn {

torch::Device select_device(const std::string& spec) {
  if (spec == "auto") return torch::cuda::is_available() ? torch::Device(torch::kCUDA) : torch::Device(torch::kCPU);
  if (spec == "cpu") return torch::Device(torch::kCPU);
  if (spec == "cuda" || spec.rfind("cuda:", 0) == 0) {
    if (!torch::cuda::is_available())
      throw UsageError("--device " + spec + ": no CUDA device is available to this libtorch", "use --device cpu");
    try {
      return torch::Device(spec);
    } catch (const std::exception&) {
      throw UsageError("--device " + spec + ": not a device name", "use auto, cpu, cuda or cuda:N");
    }
  }
  throw UsageError("--device " + spec + ": not a device name", "use auto, cpu, cuda or cuda:N");
}

namespace {
int g_threads = 1;  // the cores configure_threads gave this process

void arrange(bool bf16) {
  torch::set_num_threads(bf16 ? g_threads : 1);
  if (openblas_set_num_threads) openblas_set_num_threads(bf16 ? 1 : g_threads);
}
}  // namespace

void configure_threads(int threads) {
  // "All cores" is shared among the ranks on this node.
  const int local = std::max(1, rank_info_from_environment().local_world);
  g_threads = std::max(1, threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()) / local);
  arrange(false);
}

void use_threads_for(torch::ScalarType compute, torch::Device device) {
  arrange(device.is_cpu() && compute == torch::kBFloat16);
}

double device_total_memory(torch::Device device) {
#if defined(DNF_WITH_CUDA)
  if (device.is_cuda()) return double(at::cuda::getDeviceProperties(device.has_index() ? device.index() : 0)->totalGlobalMem);
#endif
  (void)device;
  return 0;
}

double device_peak_memory(torch::Device device) {
#if defined(DNF_WITH_CUDA)
  if (device.is_cuda()) {
    const auto stats = c10::cuda::CUDACachingAllocator::getDeviceStats(device.has_index() ? device.index() : 0);
    return double(stats.allocated_bytes[0].peak);
  }
#endif
  (void)device;
  return peak_rss_bytes();
}

bool device_has_bf16(torch::Device device) {
#if defined(DNF_WITH_CUDA)
  if (device.is_cuda()) return at::cuda::getDeviceProperties(device.has_index() ? device.index() : 0)->major >= 8;
#endif
  if (!device.is_cpu()) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512bf16");
}

}  // namespace dnf::nn
