// The dictionary network against an independent forward pass of the field: SVD round trip,
// the factorised and composed paths, truncation energy, file round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/dictionary/dictionary_file.hpp"
#include "common/dictionary/network.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "tests/unit/dictionary_fixtures.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::dictionary;

namespace {

torch::Tensor random_points(int64_t b, int64_t p, uint64_t seed) {
  torch::manual_seed(seed);
  return torch::rand({b, p, 3}) * 2 - 1;
}

// The network's code input for instance i (frame t): [z_s] or [z_s, z_m].
std::vector<double> code_input(const dnf::test::SmallField& f, int64_t i, int64_t t) {
  const int64_t ls = f.network["code_dims"][0];
  std::vector<double> c;
  if (f.network["kind"] == "shape") {
    for (int64_t j = 0; j < ls; ++j) c.push_back(f.codes[i * ls + j]);
  } else {
    const int64_t lm = f.network["code_dims"][1];
    for (int64_t j = 0; j < ls; ++j) c.push_back(f.shape_codes[i * ls + j]);
    for (int64_t j = 0; j < lm; ++j) c.push_back(f.codes[(i * f.frames + t) * lm + j]);
  }
  return c;
}

class DictionaryNetworkTest : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(DictionaryNetworkTest, FullRankRoundTripReproducesTheField) {
  torch::set_num_threads(1);
  const std::string kind = GetParam();
  dnf::test::TempDir dir;
  const auto f = dnf::test::make_small_field(kind, 3, 2, 7);
  write_small_field(f, dir.file("field.h5"));
  dnf::h5::Reader reader(dir.file("field.h5"));
  const FieldWeights w = read_field_weights(reader);
  DictionaryNetwork net(w, /*k=*/1000, /*r=*/4, /*residual_std=*/0.0);
  for (double e : net->energy()) EXPECT_NEAR(e, 1.0, 1e-12);

  const int64_t B = 3, P = 40;
  const torch::Tensor x = random_points(B, P, 1);
  std::vector<torch::Tensor> codes;
  for (int64_t i = 0; i < B; ++i) {
    const auto c = code_input(f, i, kind == "motion" ? 1 : 0);
    codes.push_back(torch::tensor(std::vector<float>(c.begin(), c.end())));
  }
  const torch::Tensor code_t = torch::stack(codes);
  const torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0).expand({B, -1}).contiguous();
  torch::NoGradGuard ng;
  const torch::Tensor yf = net->forward(code_t, coeffs, x, EvalPath::kFactorised);
  const torch::Tensor yc = net->forward(code_t, coeffs, x, EvalPath::kComposed);
  const torch::Tensor yfield = field_forward(w, code_t, x);
  const int64_t od = kind == "shape" ? 1 : 3;
  double worst = 0, worst_field = 0;
  for (int64_t i = 0; i < B; ++i) {
    const auto c = code_input(f, i, kind == "motion" ? 1 : 0);
    for (int64_t p = 0; p < P; ++p) {
      double xp[3];
      for (int k = 0; k < 3; ++k) xp[k] = x[i][p][k].item<float>();
      const auto ref = f.forward(c, xp);
      for (int64_t o = 0; o < od; ++o) {
        worst = std::max({worst, std::abs(ref[o] - yf[i][p][o].item<float>()),
                          std::abs(ref[o] - yc[i][p][o].item<float>())});
        worst_field = std::max(worst_field, std::abs(ref[o] - yfield[i][p][o].item<float>()));
      }
    }
  }
  EXPECT_LT(worst, 1e-5) << kind;
  EXPECT_LT(worst_field, 1e-5) << kind;
}

TEST_P(DictionaryNetworkTest, FactorisedAndComposedPathsAgree) {
  torch::set_num_threads(1);
  const std::string kind = GetParam();
  dnf::test::TempDir dir;
  const auto f = dnf::test::make_small_field(kind, 2, 2, 11);
  write_small_field(f, dir.file("field.h5"));
  const FieldWeights w = read_field_weights(dnf::h5::Reader(dir.file("field.h5")));
  // Truncated, with a residual of real size and perturbed per-instance coefficients.
  DictionaryNetwork net(w, /*k=*/5, /*r=*/3, /*residual_std=*/0.3);
  const int64_t B = 4, P = 64;
  torch::manual_seed(3);
  const torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0) + 0.2 * torch::randn({B, net->coeff_dim()});
  const torch::Tensor codes = torch::randn({B, w.config.code_total()});
  const torch::Tensor x = random_points(B, P, 2);
  torch::NoGradGuard ng;
  const torch::Tensor yf = net->forward(codes, coeffs, x, EvalPath::kFactorised);
  const torch::Tensor yc = net->forward(codes, coeffs, x, EvalPath::kComposed);
  EXPECT_LT((yf - yc).abs().max().item<float>(), 1e-5);
  // The residual and the truncation matter: the result is not the plain field.
  const torch::Tensor yfield = field_forward(w, codes, x);
  EXPECT_GT((yf - yfield).abs().max().item<float>(), 1e-3);
  // Truncation keeps part of the energy, reported per layer; layer 3 (width - input) and the
  // output layer are kept whole when k exceeds their rank.
  EXPECT_LT(net->energy()[0], 1.0);
  EXPECT_GT(net->energy()[0], 0.0);
  EXPECT_NEAR(net->energy()[8], 1.0, 1e-9);
}

TEST(DictionaryNetwork, PathChoiceFollowsPointsPerInstance) {
  const FieldConfig c = FieldConfig::from_json(
      R"({"kind":"shape","code_dims":[384],"frequencies":8,"width":512,"depth":8,"skip_layer":4,"output_dim":1})", "t");
  const auto s = layer_shapes(c);
  const auto k = kept_ranks(c, 384);
  EXPECT_EQ(choose_path(s, k, 256, 10), EvalPath::kFactorised);
  EXPECT_EQ(choose_path(s, k, 256, 25000), EvalPath::kComposed);
}

TEST(DictionaryNetwork, GradientsReachCoefficientsAndResidualOnBothPaths) {
  dnf::test::TempDir dir;
  const auto f = dnf::test::make_small_field("shape", 2, 1, 5);
  write_small_field(f, dir.file("field.h5"));
  const FieldWeights w = read_field_weights(dnf::h5::Reader(dir.file("field.h5")));
  DictionaryNetwork net(w, 6, 3, 0.1);
  const torch::Tensor x = random_points(2, 16, 4);
  const torch::Tensor codes = torch::randn({2, 6});
  std::vector<torch::Tensor> grads;
  for (EvalPath p : {EvalPath::kFactorised, EvalPath::kComposed}) {
    torch::Tensor q = net->initial_coefficients().unsqueeze(0).repeat({2, 1}).requires_grad_(true);
    net->zero_grad();
    net->forward(codes, q, x, p).sum().backward();
    ASSERT_TRUE(q.grad().defined());
    EXPECT_GT(q.grad().abs().sum().item<float>(), 0);
    EXPECT_GT(net->layer(0)->Ru.grad().abs().sum().item<float>(), 0);
    EXPECT_FALSE(net->layer(0)->U.requires_grad());
    grads.push_back(q.grad().clone());
  }
  EXPECT_LT((grads[0] - grads[1]).abs().max().item<float>(), 1e-4);
}


// The same round trip against the fields issue's own module: a FieldMLP written by
// nn::write_field is reproduced by the full-rank dictionary with a zero residual.
TEST_P(DictionaryNetworkTest, FullRankRoundTripOfAnNnFieldFile) {
  torch::set_num_threads(1);
  const std::string kind = GetParam();
  dnf::test::TempDir dir;
  torch::manual_seed(17);
  dnf::nn::Field f;
  f.config.kind = kind;
  f.config.code_dims = kind == "shape" ? std::vector<int64_t>{6} : std::vector<int64_t>{6, 4};
  f.config.frequencies = 3;
  f.config.width = 40;
  f.config.output_dim = kind == "shape" ? 1 : 3;
  f.config.output = kind == "shape" ? "tanh" : "offset";
  f.net = dnf::nn::FieldMLP(f.config);
  const int64_t I = 2, F = 3;
  f.names = {"a", "b"};
  if (kind == "shape") {
    f.codes = torch::randn({I, 6});
  } else {
    f.codes = torch::randn({I, F, 4});
    f.shape_codes = torch::randn({I, 6});
  }
  f.loss = {1.0f};
  {
    dnf::h5::Provenance p;
    p.format = dnf::nn::field_format(kind);
    dnf::h5::Writer w(dir.file("field.h5"), p, true);
    dnf::nn::write_field(w, f);
    w.commit();
  }
  const FieldWeights fw = read_field_weights(dnf::h5::Reader(dir.file("field.h5")));
  DictionaryNetwork net(fw, 1000, 5, 0.0);
  const torch::Tensor code = kind == "shape" ? f.codes : torch::cat({f.shape_codes, f.codes.select(1, 2)}, 1);
  const torch::Tensor x = random_points(I, 50, 8);
  torch::NoGradGuard ng;
  torch::Tensor ref = f.net->forward(code.unsqueeze(1), dnf::nn::positional_encoding(x, 3)).squeeze(1);
  if (kind == "motion") ref = ref + x;  // the motion field returns x + offset
  const torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0).repeat({I, 1});
  for (EvalPath p : {EvalPath::kFactorised, EvalPath::kComposed})
    EXPECT_LT((net->forward(code, coeffs, x, p) - ref).abs().max().item<float>(), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Kinds, DictionaryNetworkTest, ::testing::Values("shape", "motion"));
