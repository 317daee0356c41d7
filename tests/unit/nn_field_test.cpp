// Unit tests of the neural-field building blocks: encoding, MLP shapes and skip, weight-norm
// folding, field files, tensor I/O errors and checkpoints.
#include <cmath>

#include <gtest/gtest.h>

#include "common/io/error.hpp"
#include "common/nn/checkpoint.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "common/nn/tensor_io.hpp"
#include "tests/unit/test_util.hpp"

// OpenBLAS's own count (weak: another BLAS may be linked).
extern "C" int openblas_get_num_threads() __attribute__((weak));

using namespace dnf;
using namespace dnf::nn;

namespace {
FieldConfig small_config(const std::string& kind = "shape") {
  FieldConfig c;
  c.kind = kind;
  c.code_dims = kind == "shape" ? std::vector<int64_t>{5} : std::vector<int64_t>{5, 4};
  c.frequencies = 2;
  c.width = 40;
  c.depth = 8;
  c.skip_layer = 4;
  c.output_dim = kind == "shape" ? 1 : 3;
  c.output = kind == "shape" ? "tanh" : "offset";
  return c;
}
}  // namespace

TEST(Encoding, HandComputedValues) {
  // x = (0.25, -0.5, 1/3), F = 3: [pi x, sin(pi x), cos(pi x), sin(2 pi x), cos(2 pi x), sin(4 pi x), cos(4 pi x)]
  const double x[3] = {0.25, -0.5, 1.0 / 3.0};
  torch::Tensor in = torch::tensor({0.25f, -0.5f, 1.0f / 3.0f}).reshape({1, 3});
  torch::Tensor e = positional_encoding(in, 3);
  ASSERT_EQ(e.sizes(), (std::vector<int64_t>{1, 21}));
  EXPECT_EQ(encoding_dim(8), 51);  // SPEC 2
  const double pi = M_PI;
  // Hand values: sin(pi/4) = cos(pi/4) = sqrt(2)/2, sin(-pi/2) = -1, cos(-pi/2) = 0, sin(pi/3) = sqrt(3)/2 ...
  const double s2 = std::sqrt(2.0) / 2, s3 = std::sqrt(3.0) / 2;
  const double expected[21] = {pi / 4, -pi / 2, pi / 3,
                               s2,     -1,      s3,       // sin(1 pi x)
                               s2,     0,       0.5,      // cos(1 pi x)
                               1,      0,       s3,       // sin(2 pi x): sin(pi/2), sin(-pi), sin(2pi/3)
                               0,      -1,      -0.5,     // cos(2 pi x)
                               0,      0,       -s3,      // sin(4 pi x): sin(pi), sin(-2pi), sin(4pi/3)
                               -1,     1,       -0.5};    // cos(4 pi x)
  (void)x;
  for (int i = 0; i < 21; ++i) EXPECT_NEAR(e[0][i].item<double>(), expected[i], 2e-6) << "value " << i;
  // Batch dimensions are kept.
  EXPECT_EQ(positional_encoding(torch::zeros({2, 7, 3}), 4).sizes(), (std::vector<int64_t>{2, 7, 27}));
}

TEST(FieldMLP, LayerShapesAndSkip) {
  FieldConfig paper;
  paper.code_dims = {384};
  paper.frequencies = 8;
  paper.width = 512;
  EXPECT_EQ(paper.input_dim(), 435);
  EXPECT_EQ(paper.layer_out(3), 77);  // SPEC 2: 512 - 435
  EXPECT_EQ(paper.layer_in(4), 512);
  EXPECT_EQ(paper.num_layers(), 9);
  FieldConfig motion = paper;
  motion.kind = "motion";
  motion.code_dims = {384, 384};
  motion.width = 1024;
  EXPECT_EQ(motion.input_dim(), 819);
  EXPECT_EQ(motion.layer_out(3), 205);  // SPEC 3

  const FieldConfig c = small_config();
  FieldMLP net(c);
  const auto params = net->named_parameters();
  ASSERT_EQ(params.size(), 3u * 8 + 2);
  EXPECT_EQ(params["layer0.weight_v"].sizes(), (std::vector<int64_t>{40, 5 + 15}));
  EXPECT_EQ(params["layer0.weight_g"].sizes(), (std::vector<int64_t>{40}));
  EXPECT_EQ(params["layer3.weight_v"].sizes(), (std::vector<int64_t>{20, 40}));
  EXPECT_EQ(params["layer4.weight_v"].sizes(), (std::vector<int64_t>{40, 40}));
  EXPECT_EQ(params["layer8.weight"].sizes(), (std::vector<int64_t>{1, 40}));
  EXPECT_EQ(params["layer8.bias"].sizes(), (std::vector<int64_t>{1}));

  // A width that leaves no room for the skip input is rejected.
  FieldConfig bad = c;
  bad.width = 20;
  EXPECT_THROW(bad.validate("test"), InputError);
}

TEST(FieldMLP, GroupedForwardMatchesManualComputation) {
  torch::manual_seed(3);
  const FieldConfig c = small_config("motion");
  FieldMLP net(c);
  const int64_t B = 2, G = 3, P = 5;
  torch::Tensor code = torch::randn({B, G, 9});
  torch::Tensor x = torch::rand({B, P, 3}) * 2 - 1;
  torch::Tensor enc = positional_encoding(x, c.frequencies);
  torch::Tensor y = net->forward(code, enc);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{B, G, P, 3}));
  // By hand: plain matrix products with the folded weights and an explicit concatenation.
  for (int64_t b = 0; b < B; ++b)
    for (int64_t g = 0; g < G; ++g) {
      torch::Tensor input = torch::cat({code[b][g].unsqueeze(0).expand({P, -1}), enc[b]}, 1);  // (P, 24)
      torch::Tensor h = input;
      for (int64_t l = 0; l < 9; ++l) {
        if (l == 4) {
          ASSERT_EQ(h.size(1), 40 - 24);  // layer 3 outputs width - input
          h = torch::cat({h, input}, 1);
        }
        torch::Tensor W = net->named_parameters().contains("layer" + std::to_string(l) + ".weight_v")
                              ? net->named_parameters()["layer" + std::to_string(l) + ".weight_v"]
                              : net->named_parameters()["layer" + std::to_string(l) + ".weight"];
        if (l < 8) {
          torch::Tensor g = net->named_parameters()["layer" + std::to_string(l) + ".weight_g"];
          W = W * (g / W.norm(2, 1)).unsqueeze(1);
        }
        h = torch::matmul(h, W.t()) + net->named_parameters()["layer" + std::to_string(l) + ".bias"];
        if (l < 8) h = torch::relu(h);
      }
      EXPECT_TRUE(torch::allclose(y[b][g], h, 1e-5, 1e-5));
      EXPECT_TRUE(torch::allclose(net->forward_flat(input), h, 1e-5, 1e-5));
    }
}

TEST(FieldMLP, WeightNormFoldingPreservesOutputs) {
  torch::manual_seed(5);
  const FieldConfig c = small_config();
  FieldMLP wn(c);
  {  // move g away from ||v|| so the folding is not the identity
    torch::NoGradGuard ng;
    for (auto& p : wn->named_parameters())
      if (p.key().find("weight_g") != std::string::npos) p.value().mul_(torch::rand_like(p.value()) + 0.5);
  }
  FieldConfig plain_c = c;
  plain_c.weight_norm = false;
  FieldMLP plain(plain_c);
  {
    torch::NoGradGuard ng;
    auto pp = plain->named_parameters();
    for (int64_t l = 0; l < 9; ++l) {
      pp["layer" + std::to_string(l) + ".weight"].copy_(wn->weight(l));
      pp["layer" + std::to_string(l) + ".bias"].copy_(wn->bias(l));
    }
  }
  torch::Tensor in = torch::randn({64, c.input_dim()});
  EXPECT_TRUE(torch::allclose(wn->forward_flat(in), plain->forward_flat(in), 1e-5, 1e-6));
  // Initialisation like torch.nn.utils.weight_norm: g = ||v_row||, so W = v at first.
  FieldMLP fresh(c);
  EXPECT_TRUE(torch::allclose(fresh->weight(2), fresh->named_parameters()["layer2.weight_v"], 1e-6, 1e-7));
}

TEST(FieldFile, SaveLoadIsExact) {
  test::TempDir dir;
  torch::manual_seed(7);
  Field f;
  f.config = small_config("motion");
  f.net = FieldMLP(f.config);
  f.codes = torch::randn({3, 6, 4});
  f.shape_codes = torch::randn({3, 5});
  f.names = {"bear_walk", "cat_run", "dog_jump"};
  f.loss = {0.5f, 0.25f};
  const std::string path = dir.file("motion.h5");
  {
    h5::Writer w(path, test::provenance("", "nn_field_test"), false);
    write_field(w, f);
    w.commit();
  }
  h5::Reader r(path);
  // The dataset names the dictionary stage reads.
  for (const char* name : {"network/layer0/weight_v", "network/layer0/weight_g", "network/layer0/bias",
                           "network/layer8/weight", "network/layer8/bias", "codes", "shape_codes", "names", "loss"})
    EXPECT_TRUE(r.has(name)) << name;
  Field g = read_field(path, "motion");
  EXPECT_EQ(g.config.to_json(), f.config.to_json());
  EXPECT_EQ(g.names, f.names);
  EXPECT_EQ(g.loss, f.loss);
  EXPECT_TRUE(torch::equal(g.codes, f.codes));
  EXPECT_TRUE(torch::equal(g.shape_codes, f.shape_codes));
  auto a = f.net->named_parameters(), b = g.net->named_parameters();
  ASSERT_EQ(a.size(), b.size());
  for (const auto& p : a) EXPECT_TRUE(torch::equal(p.value(), b[p.key()])) << p.key();
  EXPECT_THROW(read_field(path, "shape"), InputError);  // wrong format
}

TEST(TensorIO, MissingParameterAndWrongShapeAreInputErrors) {
  torch::nn::Linear lin(4, 3);
  ArrayMap arrays = module_arrays(*lin);
  ASSERT_EQ(arrays.count("weight"), 1u);
  EXPECT_EQ(arrays["weight"].shape, (h5::Shape{3, 4}));
  arrays["weight"].shape = {3, 5};  // wrong shape
  try {
    load_module(*lin, arrays, "m.h5: net");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("weight"), std::string::npos) << what;
    EXPECT_NE(what.find("m.h5"), std::string::npos) << what;
  }
  arrays = module_arrays(*lin);
  arrays.erase("bias");
  try {
    load_module(*lin, arrays, "m.h5: net");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing parameter bias"), std::string::npos) << e.what();
  }
  EXPECT_EQ(h5_path("a.b.c"), "a/b/c");
  // Round trip of a module through arrays.
  torch::nn::Linear other(4, 3);
  load_module(*other, module_arrays(*lin), "round trip");
  EXPECT_TRUE(torch::equal(other->weight, lin->weight));
}

TEST(Checkpoint, RoundTripOfModuleOptimizerTensorAndState) {
  test::TempDir dir;
  torch::manual_seed(11);
  torch::nn::Linear lin(3, 2);
  torch::Tensor codes = torch::randn({4, 2}).requires_grad_(true);
  torch::optim::Adam adam(std::vector<torch::Tensor>{lin->weight, lin->bias, codes}, torch::optim::AdamOptions(0.01));
  auto step = [&] {
    adam.zero_grad();
    (lin->forward(torch::ones({5, 3})).sum() + codes.pow(2).sum()).backward();
    adam.step();
  };
  step();
  Checkpoint ck(dir.file("run.ckpt"));
  ck.add("lin", *lin);
  ck.add("adam", adam);
  ck.add("codes", codes);
  TrainingState s;
  s.epoch = 3;
  s.step = 7;
  s.epoch_step = 1;
  s.epoch_loss_sum = 0.125;
  s.loss_history = {1.0, 0.5, 0.25};
  s.rng = Rng(99);
  s.rng.next();
  s.extra = {{"k", 1}};
  ck.save(s, {{"a", 1}});
  step();
  const torch::Tensor after_w = lin->weight.detach().clone();
  const torch::Tensor after_c = codes.detach().clone();

  // Restore and take the same step again: identical values.
  TrainingState t;
  ck.load(t, {{"a", 1}});
  EXPECT_EQ(t.epoch, 3);
  EXPECT_EQ(t.step, 7);
  EXPECT_EQ(t.epoch_step, 1);
  EXPECT_EQ(t.loss_history, s.loss_history);
  EXPECT_EQ(t.extra, s.extra);
  EXPECT_EQ(t.rng(), s.rng());
  step();
  EXPECT_TRUE(torch::equal(lin->weight, after_w));
  EXPECT_TRUE(torch::equal(codes, after_c));
  EXPECT_THROW(ck.load(t, {{"a", 2}}), InputError);  // another configuration
  Checkpoint missing(dir.file("none.ckpt"));
  EXPECT_THROW(missing.load(t, {}), InputError);
}

TEST(Checkpoint, MetaRecordsWithMissingMistypedOrNegativeFieldsAreRefused) {
  TrainingState s;
  s.epoch = 2;
  s.loss_history = {1.0, 0.5};
  s.rng = Rng(5);
  const nlohmann::json good = training_meta(s, {{"a", 1}});
  EXPECT_EQ(training_state_from_meta(good, "c.ckpt").loss_history, s.loss_history);
  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"epoch", -1}, {"step", "7"}, {"loss_history", {1, 2, 3}}, {"rng", {1, 2}}, {"extra", 3},
           {"format", "other"}, {"epoch_loss_sum", nullptr}}) {
    nlohmann::json bad = good;
    bad[key] = value;
    try {
      training_state_from_meta(bad, "c.ckpt");
      FAIL() << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("c.ckpt"), std::string::npos) << e.what();
    }
  }
  nlohmann::json missing = good;
  missing.erase("step");
  EXPECT_THROW(training_state_from_meta(missing, "c.ckpt"), InputError);
}

TEST(TrainingLoop, NonFiniteLossIsAFailureAndKeepsTheCheckpoint) {
  test::TempDir dir;
  torch::nn::Linear lin(2, 1);
  Checkpoint ck(dir.file("x.ckpt"));
  ck.add("lin", *lin);
  CheckpointOptions o;
  o.every = 1;
  TrainingLoop loop(ck, o, {}, 1);
  loop.start();
  loop.end_step(1.0);
  loop.end_epoch();  // writes the checkpoint
  ASSERT_TRUE(ck.exists());
  EXPECT_THROW(loop.end_step(std::nan("")), Failure);
  EXPECT_THROW(loop.end_step(1e9), Failure);  // exploding: > 1000 x best epoch loss
  EXPECT_TRUE(ck.exists());
  loop.end_step(0.5);
  loop.finish();
  EXPECT_FALSE(ck.exists());
}

TEST(FieldMLP, Bfloat16ComputeStaysCloseToFloat32) {
  torch::manual_seed(13);
  const FieldConfig c = small_config("motion");
  FieldMLP net(c);
  torch::Tensor code = torch::randn({2, 3, 9}) * 0.1;
  torch::Tensor enc = positional_encoding(torch::rand({2, 50, 3}) * 2 - 1, c.frequencies);
  const torch::Tensor ref = net->forward(code, enc);
  net->set_compute_type(torch::kBFloat16);
  const torch::Tensor low = net->forward(code, enc);
  EXPECT_EQ(low.scalar_type(), torch::kFloat32);  // the output layer stays float32
  EXPECT_LT((low - ref).abs().max().item<double>(), 0.02 * ref.abs().max().item<double>() + 1e-3);
  EXPECT_EQ(compute_type_for("fp32", torch::kCPU), torch::kFloat32);
  EXPECT_EQ(compute_type_for("bf16", torch::kCPU), torch::kBFloat16);
  EXPECT_THROW(compute_type_for("fp16", torch::kCPU), UsageError);
}

TEST(Threads, TheCoresGoToTheLibraryOfThePrecisionInUse) {
  // float32: OpenBLAS does the products and has the cores, libtorch's own ops one thread;
  // bfloat16 on a CPU: oneDNN on libtorch's threads has them (and OpenBLAS one). A CUDA device's
  // host side keeps the float32 arrangement.
  const auto blas = [] { return openblas_get_num_threads ? openblas_get_num_threads() : -1; };
  configure_threads(2);
  EXPECT_EQ(torch::get_num_threads(), 1);
  const int blas_cores = blas();  // 2, or what OpenBLAS allows on this machine
  EXPECT_NE(blas_cores, 0);
  use_threads_for(torch::kBFloat16, torch::kCPU);
  EXPECT_EQ(torch::get_num_threads(), 2);
  if (openblas_get_num_threads) {
    EXPECT_EQ(blas(), 1);
  }
  use_threads_for(torch::kFloat32, torch::kCPU);
  EXPECT_EQ(torch::get_num_threads(), 1);
  EXPECT_EQ(blas(), blas_cores);
  use_threads_for(torch::kBFloat16, torch::Device(torch::kCUDA));
  EXPECT_EQ(torch::get_num_threads(), 1);
  configure_threads(1);
  use_threads_for(torch::kBFloat16, torch::kCPU);
  EXPECT_EQ(torch::get_num_threads(), 1);
  use_threads_for(torch::kFloat32, torch::kCPU);
}
