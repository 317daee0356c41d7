// The dictionary network against an independent forward pass of the field: SVD round trip,
// the factorised and composed paths, truncation energy, file round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "common/dictionary/dictionary_file.hpp"
#include "common/dictionary/network.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "common/io/error.hpp"
#include "common/nn/tensor_io.hpp"
#include "tests/unit/dictionary_fixtures.hpp"
#include "tests/unit/test_util.hpp"

using namespace dnf::dictionary;

namespace {

// The code-only field of a field file at x (B, P, 3) for codes (B, C) (motion: x + offset).
torch::Tensor field_forward(dnf::nn::Field& f, const torch::Tensor& codes, const torch::Tensor& x) {
  const torch::Tensor y =
      f.net->forward(codes.unsqueeze(1), dnf::nn::positional_encoding(x, f.config.frequencies)).squeeze(1);
  return f.config.output == "offset" ? x + y : y;
}

// A small field (make_small_field) through its file, as the programs read it.
dnf::nn::Field read_small_field(const std::string& kind, int64_t instances, int64_t frames, uint64_t seed) {
  dnf::test::TempDir dir;
  write_small_field(dnf::test::make_small_field(kind, instances, frames, seed), dir.file("field.h5"));
  return dnf::nn::read_field(dir.file("field.h5"));
}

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

}  // namespace

// The kind of field ("shape", "motion"); outside the anonymous namespace, since the test classes
// GoogleTest derives from it have external linkage.
class DictionaryNetworkTest : public ::testing::TestWithParam<std::string> {};

TEST_P(DictionaryNetworkTest, FullRankRoundTripReproducesTheField) {
  torch::set_num_threads(1);
  const std::string kind = GetParam();
  dnf::test::TempDir dir;
  const auto f = dnf::test::make_small_field(kind, 3, 2, 7);
  write_small_field(f, dir.file("field.h5"));
  dnf::nn::Field w = dnf::nn::read_field(dir.file("field.h5"));
  DictionaryNetwork net(w.net, /*k=*/1000, /*r=*/4, /*residual_std=*/0.0);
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
  dnf::nn::Field w = read_small_field(kind, 2, 2, 11);
  // Truncated, with a residual of real size and perturbed per-instance coefficients. (Seeded
  // first: the residual's initialisation draws from torch's generator, which libtorch seeds
  // differently in every process.)
  torch::manual_seed(2);
  DictionaryNetwork net(w.net, /*k=*/5, /*r=*/3, /*residual_std=*/0.3);
  const int64_t B = 4, P = 64;
  torch::manual_seed(3);
  const torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0) + 0.2 * torch::randn({B, net->coeff_dim()});
  const torch::Tensor codes = torch::randn({B, w.config.code_dim()});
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

TEST_P(DictionaryNetworkTest, Bfloat16ProductsStayCloseToFloat32OnBothPaths) {
  // precision bf16: the hidden layers' products in bf16; the output (its layer in float32), the
  // factors, the coefficients and their gradients stay float32 and close to the float32 pass.
  torch::set_num_threads(1);
  const std::string kind = GetParam();
  dnf::nn::Field w = read_small_field(kind, 2, 2, 17);
  torch::manual_seed(4);  // the residual's initialisation (see FactorisedAndComposedPathsAgree)
  DictionaryNetwork net(w.net, /*k=*/5, /*r=*/3, /*residual_std=*/0.3);
  const int64_t B = 3, P = 200;
  torch::manual_seed(5);
  const torch::Tensor start = net->initial_coefficients().unsqueeze(0) + 0.1 * torch::randn({B, net->coeff_dim()});
  const torch::Tensor codes = torch::randn({B, w.config.code_dim()});
  const torch::Tensor x = random_points(B, P, 6);
  for (EvalPath path : {EvalPath::kFactorised, EvalPath::kComposed}) {
    torch::Tensor out[2], grad_q[2], grad_r[2];
    for (int pass = 0; pass < 2; ++pass) {
      net->set_compute_type(pass == 0 ? torch::kFloat32 : torch::kBFloat16);
      torch::Tensor q = start.clone().requires_grad_(true);
      net->zero_grad();
      out[pass] = net->forward(codes, q, x, path);
      (out[pass] * out[pass]).sum().backward();
      grad_q[pass] = q.grad().clone();
      grad_r[pass] = net->layer(1)->Ru.grad().clone();
    }
    net->set_compute_type(torch::kFloat32);
    const char* name = path == EvalPath::kFactorised ? "factorised" : "composed";
    EXPECT_EQ(out[1].scalar_type(), torch::kFloat32) << name;
    EXPECT_EQ(grad_q[1].scalar_type(), torch::kFloat32) << name;
    EXPECT_EQ(net->layer(1)->Ru.scalar_type(), torch::kFloat32) << name;
    const double scale = out[0].abs().max().item<double>();
    const double diff = (out[1] - out[0]).abs().max().item<double>();
    // Within 4% of the output's range (measured with this seed: 1.5% shape and 1.6% motion on the
    // factorised path, 0.6% and 0.7% composed; unseeded, some residuals reached 6%).
    EXPECT_LT(diff, 0.04 * scale + 1e-3) << kind << " " << name;
    EXPECT_GT(diff, 0.0) << kind << " " << name;  // the bf16 products did run
    for (const torch::Tensor* g : {grad_q, grad_r}) {
      const double cos = (g[0] * g[1]).sum().item<double>() / (g[0].norm() * g[1].norm()).item<double>();
      EXPECT_GT(cos, 0.99) << kind << " " << name;
    }
  }
}

TEST(DictionaryNetwork, PathChoiceFollowsPointsPerInstance) {
  const FieldConfig c = FieldConfig::from_json(
      nlohmann::json::parse(
          R"({"kind":"shape","code_dims":[384],"frequencies":8,"width":512,"depth":8,"skip_layer":4,"output_dim":1,"output":"tanh"})"),
      "t");
  const auto s = c.layer_shapes();
  const auto k = c.kept_ranks(384);
  EXPECT_EQ(choose_path(s, k, 256, 10), EvalPath::kFactorised);
  EXPECT_EQ(choose_path(s, k, 256, 25000), EvalPath::kComposed);
}

TEST(DictionaryNetwork, GradientsReachCoefficientsAndResidualOnBothPaths) {
  dnf::nn::Field w = read_small_field("shape", 2, 1, 5);
  torch::manual_seed(1);  // the residual's initialisation and the codes
  DictionaryNetwork net(w.net, 6, 3, 0.1);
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
    dnf::h5::Writer w(dir.file("field.h5"), dnf::h5::Provenance(), true);
    dnf::nn::write_field(w, f);
    w.commit();
  }
  dnf::nn::Field fw = dnf::nn::read_field(dir.file("field.h5"));
  DictionaryNetwork net(fw.net, 1000, 5, 0.0);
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

// Every field fit-shape / fit-motion can write (any combination of the boundary values of their
// declared key ranges that makes a network) is accepted by svd-compress and round-trips through
// the dictionary file: one FieldConfig, one validation, one weight reader.
TEST(DictionaryNetwork, EveryFieldTheFitsWriteIsAcceptedBySvdCompress) {
  torch::set_num_threads(1);
  dnf::test::TempDir dir;
  int accepted = 0, refused = 0;
  for (const std::string kind : {"shape", "motion"})
    for (int64_t freq : {int64_t(0), int64_t(2), dnf::formats::kMaxFrequencies})
      for (int64_t depth : {1, 2, 8})
        for (int64_t skip : {int64_t(0), int64_t(1), depth - 1, depth, int64_t(100)})
          for (int64_t code : {1, 16})
            for (int64_t extra : {-2, 1, 9}) {
              FieldConfig c;
              c.kind = kind;
              c.code_dims = kind == "shape" ? std::vector<int64_t>{code} : std::vector<int64_t>{7, code};
              c.frequencies = freq;
              c.depth = depth;
              c.skip_layer = skip;
              c.width = std::max<int64_t>(1, c.input_dim() + extra);
              c.output_dim = kind == "shape" ? 1 : 3;
              c.output = kind == "shape" ? "tanh" : "offset";
              try {
                c.validate("test");
              } catch (const dnf::InputError&) {
                ++refused;  // fit-shape refuses it too (same validation): nothing is written
                continue;
              }
              dnf::nn::Field f;
              f.config = c;
              f.net = dnf::nn::FieldMLP(c);
              f.names = {"a"};
              f.codes = kind == "shape" ? torch::randn({1, code}) : torch::randn({1, 2, code});
              if (kind == "motion") f.shape_codes = torch::randn({1, 7});
              const std::string path = dir.file("f.h5");
              {
                dnf::h5::Writer w(path, dnf::h5::Provenance(), true);
                dnf::nn::write_field(w, f);
                w.commit();
              }
              dnf::nn::Field back;
              ASSERT_NO_THROW(back = dnf::nn::read_field(path)) << c.to_json().dump();
              for (int64_t k : {1, 1000})
                for (int64_t r : {0, 3}) {
                  DictionaryNetwork net(back.net, k, r, 0.0);
                  dnf::formats::DictionaryFile d;
                  d.config = c;
                  d.k = k;
                  d.r = r;
                  d.layout = net->token_layout();
                  d.layers = net->layers();
                  d.names = {"a"};
                  const int64_t D = dnf::formats::layout_size(d.layout);
                  d.features = kind == "shape" ? dnf::h5::Array<float>{{1, D}, std::vector<float>(D)}
                                               : dnf::h5::Array<float>{{1, 2, D}, std::vector<float>(2 * D)};
                  d.codes = dnf::nn::to_array(f.codes);
                  if (kind == "motion") d.shape_codes = dnf::nn::to_array(f.shape_codes);
                  {
                    dnf::h5::Writer w(dir.file("d.h5"), dnf::h5::Provenance(), true);
                    dnf::formats::write_dictionary_file(w, d);
                    w.commit();
                  }
                  ASSERT_NO_THROW(load_dictionary(dir.file("d.h5"))) << c.to_json().dump() << " k " << k << " r " << r;
                }
              ++accepted;
            }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(refused, 10);  // the width/skip rule does refuse some combinations
}
