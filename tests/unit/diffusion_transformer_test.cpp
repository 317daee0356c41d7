// Diffusion transformers: parameter counts (formula vs modules; paper sizes), output shapes,
// timestep tokens, the latent condition's collapse to an affine map, prior file round trips.
#include <gtest/gtest.h>

#include <cmath>

#include "common/diffusion/prior.hpp"
#include "common/io/error.hpp"
#include "common/diffusion/transformer.hpp"
#include "test_util.hpp"

using namespace dnf;
using namespace dnf::diffusion;

namespace {
TokenLayout paper_shape_layout() {
  TokenLayout l{{"code", 384}};
  const int64_t c[9] = {640, 640, 640, 333, 640, 640, 640, 640, 257};
  for (int i = 0; i < 9; ++i) l.push_back({"layer" + std::to_string(i), c[i]});
  return l;
}
TokenLayout paper_motion_layout() {
  TokenLayout l{{"code", 384}};
  const int64_t c[9] = {1280, 1280, 1280, 717, 1280, 1280, 1280, 1280, 515};
  for (int i = 0; i < 9; ++i) l.push_back({"layer" + std::to_string(i), c[i]});
  return l;
}
TokenLayout tiny_shape() { return {{"code", 6}, {"layer0", 5}, {"layer1", 3}}; }
TokenLayout tiny_motion() { return {{"code", 4}, {"layer0", 3}}; }

MotionModelConfig tiny_motion_config(const std::string& cond) {
  MotionModelConfig c;
  c.layout = tiny_motion();
  c.shape_layout = tiny_shape();
  c.window = 6;
  c.width = 16;
  c.blocks = 2;
  c.heads = 2;
  c.condition = cond;
  return c;
}
}  // namespace

TEST(DiffusionTransformer, ParameterFormulaMatchesTheModules) {
  ShapeModelConfig s;
  s.layout = tiny_shape();
  s.width = 16;
  s.blocks = 3;
  s.heads = 4;
  EXPECT_EQ(parameter_count(*ShapeTransformer(s)), count_parameters(s));
  for (const char* cond : {"tokens", "latent"}) {
    const auto m = tiny_motion_config(cond);
    EXPECT_EQ(parameter_count(*MotionTransformer(m)), count_parameters(m)) << cond;
  }
}

TEST(DiffusionTransformer, PaperSizedModelsHaveThePublishedParameterCounts) {
  ShapeModelConfig s;
  s.layout = paper_shape_layout();
  ASSERT_EQ(layout_size(s.layout), 5454);
  s.width = 1280;
  s.blocks = 32;
  s.heads = 16;
  const double shape = double(count_parameters(s));
  std::printf("paper shape model: %.1fM parameters\n", shape / 1e6);
  EXPECT_NEAR(shape, 644e6, 0.01 * 644e6);
  MotionModelConfig m;
  m.layout = paper_motion_layout();
  ASSERT_EQ(layout_size(m.layout), 10576);
  m.shape_layout = paper_shape_layout();
  m.window = 6;
  m.width = 1280;
  m.blocks = 32;
  m.heads = 16;
  m.condition = "latent";
  const double motion = double(count_parameters(m));
  m.condition = "tokens";
  const double motion_tokens = double(count_parameters(m));
  std::printf("paper motion model: %.1fM parameters (latent), %.1fM (tokens)\n", motion / 1e6, motion_tokens / 1e6);
  EXPECT_NEAR(motion, 1.0e9, 0.05e9);
  EXPECT_GT(motion_tokens, motion);
}

TEST(DiffusionTransformer, OutputShapesAtTinySizes) {
  torch::manual_seed(0);
  ShapeModelConfig s;
  s.layout = tiny_shape();
  s.width = 16;
  s.blocks = 2;
  s.heads = 2;
  ShapeTransformer net(s);
  auto y = net->forward(torch::randn({5, 14}), torch::tensor({0, 1, 2, 3, 99}, torch::kLong));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{5, 14}));
  EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
  for (const char* cond : {"tokens", "latent"}) {
    const auto c = tiny_motion_config(cond);
    MotionTransformer m(c);
    auto x = torch::randn({3, 6, 7});
    auto out = m->forward(x, torch::tensor({5, 0, 40}, torch::kLong), torch::randn({3, c.condition_dim()}));
    EXPECT_EQ(out.sizes(), (std::vector<int64_t>{3, 6, 7})) << cond;
    // A shorter window (the frame embedding is sliced) also works.
    EXPECT_EQ(m->forward(x.narrow(1, 0, 4), torch::tensor({1, 2, 3}, torch::kLong), torch::randn({3, c.condition_dim()})).sizes(),
              (std::vector<int64_t>{3, 4, 7}));
  }
  EXPECT_EQ(tiny_motion_config("latent").condition_dim(), 6);
  EXPECT_EQ(tiny_motion_config("tokens").condition_dim(), 14);
}

TEST(DiffusionTransformer, TimestepTokenHasSinCosAndT) {
  auto tok = timestep_token(torch::tensor({0, 3}, torch::kLong));
  ASSERT_EQ(tok.sizes(), (std::vector<int64_t>{2, 257}));
  EXPECT_TRUE(torch::allclose(tok[0].narrow(0, 0, 128), torch::zeros({128})));
  EXPECT_TRUE(torch::allclose(tok[0].narrow(0, 128, 128), torch::ones({128})));
  EXPECT_FLOAT_EQ(tok[1][256].item<float>(), 3.0f);
  // w_i = 2^linspace(0, 20, 128): w_0 = 1, w_127 = 2^20.
  EXPECT_NEAR(tok[1][0].item<double>(), std::sin(3.0), 1e-6);
  EXPECT_NEAR(tok[1][127].item<double>(), std::sin(3.0 * 1048576.0), 1e-5);
  EXPECT_NEAR(tok[1][128 + 1].item<double>(), std::cos(3.0 * std::pow(2.0, 20.0 / 127)), 1e-5);
}

TEST(DiffusionTransformer, CrossAttentionToOneVectorIsAnAffineMapOfIt) {
  // The reference's latent condition: one key, softmax = 1, output = out(v(z)) for any query.
  torch::manual_seed(1);
  Attention a(8, 2, 5);
  auto z = torch::randn({3, 1, 5});
  auto q1 = torch::randn({3, 4, 8}), q2 = torch::randn({3, 4, 8});
  auto y1 = a->forward(q1, z), y2 = a->forward(q2, z);
  EXPECT_TRUE(torch::allclose(y1, y2, 1e-5, 1e-6));
  // The general form, written out: softmax(q k^T / sqrt(dh)) v per head, then out.
  auto qh = a->q(q1).view({3, 4, 2, 4}).transpose(1, 2), kh = a->k(z).view({3, 1, 2, 4}).transpose(1, 2);
  auto vh = a->v(z).view({3, 1, 2, 4}).transpose(1, 2);
  auto att = torch::softmax(torch::matmul(qh, kh.transpose(-2, -1)) / 2.0, -1);
  auto expect = a->out(torch::matmul(att, vh).transpose(1, 2).reshape({3, 4, 8}));
  EXPECT_TRUE(torch::allclose(y1, expect, 1e-5, 1e-6));
  // Two keys take the general path and depend on the query.
  auto z2 = torch::randn({3, 2, 5});
  EXPECT_FALSE(torch::allclose(a->forward(q1, z2), a->forward(q2, z2), 1e-3, 1e-4));
}

TEST(DiffusionTransformer, Bf16AutocastStaysCloseToFp32) {
  // precision bf16: the same weights, products in bf16, output, weights and gradients in fp32.
  torch::manual_seed(3);
  ShapeModelConfig s;
  s.layout = tiny_shape();
  s.width = 32;
  s.blocks = 2;
  s.heads = 2;
  ShapeTransformer net(s);
  const auto x = torch::randn({6, 14});
  const auto t = torch::tensor({0, 5, 50, 100, 250, 499}, torch::kLong);
  auto rel = [](const torch::Tensor& a, const torch::Tensor& b) { return ((a - b).norm() / b.norm()).item<double>(); };
  const auto y32 = net->forward(x, t);
  auto g32 = torch::autograd::grad({y32.pow(2).mean()}, net->parameters());
  net->set_compute_type(torch::kBFloat16);
  const auto y16 = net->forward(x, t);
  EXPECT_EQ(y16.scalar_type(), torch::kFloat);
  EXPECT_LT(rel(y16, y32), 0.03);
  auto g16 = torch::autograd::grad({y16.pow(2).mean()}, net->parameters());
  double dot = 0, n32 = 0, n16 = 0;
  for (size_t i = 0; i < g32.size(); ++i) {
    EXPECT_EQ(g16[i].scalar_type(), torch::kFloat);
    dot += (g16[i] * g32[i]).sum().item<double>();
    n32 += g32[i].pow(2).sum().item<double>();
    n16 += g16[i].pow(2).sum().item<double>();
  }
  EXPECT_GT(dot / std::sqrt(n32 * n16), 0.99);  // the same descent direction
  for (const char* cond : {"tokens", "latent"}) {
    MotionTransformer m(tiny_motion_config(cond));
    const auto xm = torch::randn({3, 6, 7});
    const auto tm = torch::tensor({5, 0, 40}, torch::kLong);
    const auto c = torch::randn({3, tiny_motion_config(cond).condition_dim()});
    const auto m32 = m->forward(xm, tm, c);
    m->set_compute_type(torch::kBFloat16);
    const auto m16 = m->forward(xm, tm, c);
    EXPECT_EQ(m16.scalar_type(), torch::kFloat) << cond;
    EXPECT_LT(rel(m16, m32), 0.03) << cond;
  }
  // Autocast is off again outside the forward pass.
  EXPECT_EQ(torch::mm(torch::randn({2, 2}), torch::randn({2, 2})).scalar_type(), torch::kFloat);
}

TEST(DiffusionPrior, FilesRoundTripTheModelAndStatistics) {
  test::TempDir dir;
  torch::manual_seed(2);
  MotionPrior p;
  p.config = tiny_motion_config("tokens");
  p.diffusion.timesteps = 50;
  p.net = MotionTransformer(p.config);
  p.stats = Standardizer::fit(torch::randn({10, 6, 7}) * 3 + 1);
  p.condition_stats = Standardizer::fit(torch::randn({10, 14}));
  p.loss = {1.0f, 0.5f};
  h5::Provenance prov;
  prov.format = "dnf.motion-prior";
  {
    h5::Writer w(dir.file("m.h5"), prov, false);
    write_prior(w, p);
    w.commit();
  }
  MotionPrior q = read_motion_prior(dir.file("m.h5"));
  EXPECT_EQ(q.config.to_json(), p.config.to_json());
  EXPECT_EQ(q.diffusion.timesteps, 50);
  EXPECT_EQ(q.loss, p.loss);
  EXPECT_TRUE(torch::equal(q.stats.std, p.stats.std));
  auto x = torch::randn({2, 6, 7});
  auto t = torch::tensor({3, 7}, torch::kLong);
  auto c = torch::randn({2, 14});
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::equal(q.net->forward(x, t, c), p.net->forward(x, t, c)));
  // Standardisation inverts exactly (to rounding).
  auto v = torch::randn({4, 7});
  EXPECT_TRUE(torch::allclose(p.stats.invert(p.stats.apply(v)), v, 1e-5, 1e-5));
  // A shape prior is refused as a motion prior, naming the file.
  EXPECT_THROW(read_shape_prior(dir.file("m.h5")), dnf::InputError);
}
