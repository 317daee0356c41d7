// GPU parity of the field network: the same parameters on CUDA and on the CPU give the same
// outputs and gradients (float32), and bf16 on the GPU stays within the tolerance of the CPU's
// bf16 tests. Built only with a CUDA libtorch (DNF_WITH_CUDA); skipped, saying so, when the
// machine has no CUDA device.
#include <gtest/gtest.h>
#include <torch/torch.h>

#if defined(DNF_WITH_CUDA)
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"

namespace dnf::nn {
namespace {

FieldConfig paper_motion() {
  FieldConfig c;
  c.kind = "motion";
  c.code_dims = {384, 384};
  c.frequencies = 8;
  c.width = 1024;
  c.output_dim = 3;
  c.output = "offset";
  return c;
}

double relative(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a.cpu() - b.cpu()).norm() / b.cpu().norm().clamp_min(1e-30)).item<double>();
}

TEST(GpuParity, FieldForwardAndGradientsMatchTheCpu) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device on this machine (GPU test)";
  torch::manual_seed(3);
  FieldMLP cpu(paper_motion());
  FieldMLP gpu(paper_motion());
  {
    torch::NoGradGuard ng;
    auto a = cpu->parameters(), b = gpu->parameters();
    for (size_t i = 0; i < a.size(); ++i) b[i].copy_(a[i]);
  }
  gpu->to(torch::kCUDA);
  const torch::Tensor code = torch::randn({2, 16, 768}) * 0.1, x = torch::rand({2, 4096, 3}) * 2 - 1;
  const torch::Tensor yc = cpu->forward(code, positional_encoding(x, 8));
  const torch::Tensor yg = gpu->forward(code.cuda(), positional_encoding(x.cuda(), 8));
  EXPECT_LT(relative(yg, yc), 1e-4);
  yc.abs().mean().backward();
  yg.abs().mean().backward();
  auto a = cpu->parameters(), b = gpu->parameters();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_LT(relative(b[i].grad(), a[i].grad()), 1e-3) << i;
}

TEST(GpuParity, Bf16OnTheGpuStaysCloseToFloat32) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device on this machine (GPU test)";
  if (!device_has_bf16(torch::Device(torch::kCUDA))) GTEST_SKIP() << "this GPU has no native bf16 (GPU test)";
  torch::manual_seed(4);
  FieldMLP net(paper_motion());
  net->to(torch::kCUDA);
  const torch::Tensor code = torch::randn({2, 16, 768}, torch::kCUDA) * 0.1,
                      x = torch::rand({2, 4096, 3}, torch::kCUDA) * 2 - 1;
  const torch::Tensor y32 = net->forward(code, positional_encoding(x, 8));
  net->set_compute_type(torch::kBFloat16);
  const torch::Tensor y16 = net->forward(code, positional_encoding(x, 8));
  EXPECT_EQ(y16.scalar_type(), torch::kFloat32);  // the output layer stays float32
  EXPECT_LT(relative(y16, y32), 3e-2);
}

}  // namespace
}  // namespace dnf::nn
#endif
