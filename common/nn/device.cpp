// Device selection and thread configuration (see device.hpp).
#include "common/nn/device.hpp"

#include <thread>

#include "common/io/error.hpp"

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

void configure_threads(int threads) {
  torch::set_num_threads(1);
  int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
  if (n < 1) n = 1;
  if (openblas_set_num_threads) openblas_set_num_threads(n);
}

}  // namespace dnf::nn
