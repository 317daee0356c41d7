// Flat parameter buffers: parameters and gradients stay views of their group's buffer, an
// optimiser over the buffers takes the same steps as over the parameters, and a module loaded
// from an archive is gathered back into the buffers.
#include <sstream>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/nn/flat_parameters.hpp"

namespace dnf::nn {
namespace {

struct Net : torch::nn::Module {
  torch::nn::Linear a{nullptr}, b{nullptr};
  torch::nn::LayerNorm norm{nullptr};
  Net() {
    a = register_module("a", torch::nn::Linear(5, 7));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({7})));
    b = register_module("b", torch::nn::Linear(7, 3));
  }
  torch::Tensor forward(const torch::Tensor& x) { return b(torch::gelu(norm(a(x)))); }
};

// The two groups of the diffusion trainers: matrices (decayed) and the rest.
std::vector<std::vector<torch::Tensor>> groups_of(Net& net) {
  std::vector<std::vector<torch::Tensor>> g(2);
  for (const auto& p : net.parameters()) g[p.dim() == 2 ? 0 : 1].push_back(p);
  return g;
}

torch::optim::AdamW adamw(const std::vector<std::vector<torch::Tensor>>& groups) {
  std::vector<torch::optim::OptimizerParamGroup> pg;
  pg.emplace_back(groups[0], std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(0.01).weight_decay(0.1)));
  pg.emplace_back(groups[1], std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions(0.01).weight_decay(0.0)));
  return torch::optim::AdamW(std::move(pg), torch::optim::AdamWOptions(0.01));
}

void train(Net& net, torch::optim::Optimizer& opt, int steps) {
  torch::manual_seed(3);
  for (int i = 0; i < steps; ++i) {
    const auto x = torch::randn({16, 5});
    opt.zero_grad();
    net.forward(x).pow(2).sum().backward();
    opt.step();
  }
}

// buffer_elements: one buffer per group (large) or several (small).
void expect_same_steps(int64_t buffer_elements, size_t buffers_in_group0) {
  torch::manual_seed(1);
  Net plain;
  torch::manual_seed(1);
  Net flat_net;
  const auto before = flat_net.parameters()[0].clone();
  FlatParameters flat(groups_of(flat_net), buffer_elements);
  EXPECT_TRUE(flat.gathered());
  EXPECT_TRUE(torch::equal(flat_net.parameters()[0], before));  // values kept
  ASSERT_EQ(flat.buffers(0).size(), buffers_in_group0);
  int64_t total0 = 0, total1 = 0;
  for (const auto& b : flat.buffers(0)) total0 += b.numel();
  for (const auto& b : flat.buffers(1)) total1 += b.numel();
  EXPECT_EQ(total0, 5 * 7 + 7 * 3);
  EXPECT_EQ(total1, 7 + 7 + 7 + 3);

  auto opt_plain = adamw(groups_of(plain));
  auto opt_flat = adamw({flat.buffers(0), flat.buffers(1)});
  train(plain, opt_plain, 20);
  train(flat_net, opt_flat, 20);
  EXPECT_TRUE(flat.gathered());  // zero_grad and backward kept the gradient views
  const auto p = plain.parameters(), q = flat_net.parameters();
  ASSERT_EQ(p.size(), q.size());
  for (size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::allclose(p[i], q[i], 1e-6, 1e-7)) << "parameter " << i;
  // The trained parameters differ from where they started (the test can fail).
  EXPECT_GT((q[0] - before).abs().max().item<float>(), 1e-3);
}

TEST(FlatParameters, AnOptimiserOverTheBuffersStepsLikeOneOverTheParameters) {
  expect_same_steps(1 << 18, 1);
  expect_same_steps(40, 2);  // 5 x 7 = 35 fits, 7 x 3 = 21 does not: a second buffer
  expect_same_steps(1, 2);   // every parameter larger than a buffer: one buffer each
}

TEST(FlatParameters, AModuleLoadedFromAnArchiveIsGatheredBack) {
  torch::manual_seed(1);
  Net source;
  torch::optim::SGD sgd(source.parameters(), 0.1);
  train(source, sgd, 3);
  std::stringstream bytes;
  {
    torch::serialize::OutputArchive out;
    source.save(out);
    out.save_to(bytes);
  }
  torch::manual_seed(2);
  Net net;
  FlatParameters flat(groups_of(net));
  torch::serialize::InputArchive in;
  in.load_from(bytes);
  net.load(in);
  EXPECT_FALSE(flat.gathered());  // libtorch's read replaced the parameters' storage
  flat.gather();
  EXPECT_TRUE(flat.gathered());
  const auto p = source.parameters(), q = net.parameters();
  for (size_t i = 0; i < p.size(); ++i) EXPECT_TRUE(torch::equal(p[i], q[i])) << "parameter " << i;
  // The buffers hold the loaded values: a step through the buffers moves the module.
  auto opt = adamw({flat.buffers(0), flat.buffers(1)});
  train(net, opt, 1);
  EXPECT_FALSE(torch::equal(p[0], q[0]));
}

}  // namespace
}  // namespace dnf::nn
