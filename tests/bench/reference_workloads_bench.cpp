// The reference harness's workloads, one JSON line each (make bench stores them in
// build/bench/reference-workloads.jsonl), so our numbers sit next to the reference's row by row:
//   shape_mlp_step          paper shape field, 4 x 4,096 points, one Adam step (fp32, bf16)
//   pose_mlp_step           paper motion field, 16,384 point-frames (2 x 512 x 16), one step over all frames
//   dict_ft_step            shape dictionary k 384, r 256 of the paper field, 4 x 4,096 points (fp32, bf16)
//   diffusion_train_step    width 256, 4 blocks, 4 heads, batch 8: shape [8, 5454]; motion [8, 6, 10576], 384-d condition
//   paper_transformer_forward  1280 wide, 32 blocks, 16 heads, batch 1, shape and motion (no grad)
//   ddim_sample             4 samples of the small shape model + one motion window, 500 and 50 steps
//   mesh_extract            the paper shape network's cost per point on a clamped sphere SDF, N = 64, 128
//                           (dense and sparse) and 256 (sparse); and dense N = 128 in bf16 as extract
//                           runs it (near-surface values again in fp32)
// Each line: bench, variant, config, median_s, min_s, repeats and gflops where it applies.
// Usage: reference_workloads_bench [NAME...] (default: all).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "common/diffusion/ddim.hpp"
#include "common/diffusion/schedule.hpp"
#include "common/diffusion/transformer.hpp"
#include "common/dictionary/network.hpp"
#include "common/meshing/sdf_grid.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "common/nn/flat_parameters.hpp"

using namespace dnf;
using nlohmann::json;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Runs `fn` after `warmup` calls until `repeats` runs or `budget` seconds (at least 3 runs).
template <class Fn>
json timed(Fn fn, int warmup, int repeats, double budget) {
  for (int i = 0; i < warmup; ++i) fn();
  std::vector<double> t;
  const double start = now();
  while ((int)t.size() < repeats && (t.size() < 3 || now() - start < budget)) {
    const double t0 = now();
    fn();
    t.push_back(now() - t0);
  }
  std::vector<double> s = t;
  std::sort(s.begin(), s.end());
  return {{"median_s", s[s.size() / 2]}, {"min_s", s.front()}, {"repeats", (int64_t)s.size()}};
}

void emit(const std::string& bench, const std::string& variant, const json& config, json timing, double flops = 0) {
  json line = {{"bench", bench}, {"variant", variant}, {"config", config}};
  line.update(timing);
  if (flops > 0) line["gflops"] = flops / timing["median_s"].get<double>() / 1e9;
  std::cout << line.dump() << std::endl;
  std::fprintf(stderr, "%s %s: median %.4f s\n", bench.c_str(), variant.c_str(), timing["median_s"].get<double>());
}

nn::FieldConfig paper_field(const std::string& kind) {
  nn::FieldConfig c;
  c.kind = kind;
  c.code_dims = kind == "shape" ? std::vector<int64_t>{384} : std::vector<int64_t>{384, 384};
  c.frequencies = 8;
  c.width = kind == "shape" ? 512 : 1024;
  c.depth = 8;
  c.skip_layer = 4;
  c.output_dim = kind == "shape" ? 1 : 3;
  c.output = kind == "shape" ? "tanh" : "offset";
  return c;
}

// Multiply-adds per point of one forward pass (the code's share of the first and skip layers
// is per instance; the reference harness counts it per point as well, so do we).
double macs_per_point(const nn::FieldConfig& c) {
  double m = 0;
  for (const auto& l : c.layer_shapes()) m += double(l.in) * double(l.out);
  return m;
}

diffusion::TokenLayout paper_layout(int64_t code, int64_t r, const nn::FieldConfig& c) {
  diffusion::TokenLayout l{{"code", code}};
  int64_t i = 0;
  for (const auto& s : c.layer_shapes())
    l.push_back({"layer" + std::to_string(i++), std::min<int64_t>(c.kind == "shape" ? 384 : 768, std::min(s.in, s.out)) + r});
  return l;
}

void field_step(const std::string& kind, torch::ScalarType type) {
  const nn::FieldConfig c = paper_field(kind);
  const int64_t B = kind == "shape" ? 4 : 2, P = kind == "shape" ? 4096 : 512, T = kind == "shape" ? 1 : 16;
  torch::manual_seed(1);
  nn::FieldMLP net(c);
  net->set_compute_type(type);
  nn::use_threads_for(type, torch::kCPU);  // as the programs arrange their threads
  torch::Tensor codes = torch::randn({B, T, c.code_dim()}).mul_(0.01).requires_grad_(true);
  std::vector<torch::Tensor> params = net->parameters();
  params.push_back(codes);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(5e-4));
  const torch::Tensor x = torch::rand({B, P, 3}) * 2 - 1;
  const torch::Tensor y = torch::rand({B, T, P, c.output_dim});
  auto step = [&] {
    adam.zero_grad();
    (net->forward(codes, nn::positional_encoding(x, c.frequencies)) - y).abs().mean().backward();
    adam.step();
  };
  const double rows = double(B * P * T);
  emit(kind == "shape" ? "shape_mlp_step" : "pose_mlp_step", type == torch::kBFloat16 ? "bf16" : "fp32",
       {{"width", c.width}, {"depth", 8}, {"batch", B}, {"points", P}, {"frames", T}, {"rows", rows}},
       timed(step, 1, 10, 20.0), 6.0 * macs_per_point(c) * rows);
}

void dict_step(torch::ScalarType type) {
  const nn::FieldConfig c = paper_field("shape");
  const int64_t B = 4, P = 4096;
  torch::manual_seed(1);
  dictionary::DictionaryNetwork net(nn::FieldMLP(c), 384, 256, 1e-3);
  net->set_compute_type(type);
  nn::use_threads_for(type, torch::kCPU);  // as the programs arrange their threads
  torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0).repeat({B, 1}).requires_grad_(true);
  const torch::Tensor codes = torch::randn({B, c.code_dim()}).mul_(0.01);
  const torch::Tensor x = torch::rand({B, P, 3}) * 2 - 1;
  std::vector<torch::Tensor> params = net->parameters();
  params.push_back(coeffs);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(1e-4));
  const auto path = dictionary::choose_path(c.layer_shapes(), net->ranks(), net->r(), P);
  auto step = [&] {
    adam.zero_grad();
    net->forward(codes, coeffs, x, path).abs().mean().backward();
    adam.step();
  };
  const std::string precision = type == torch::kBFloat16 ? "bf16" : "fp32";
  emit("dict_ft_step", precision + (path == dictionary::EvalPath::kComposed ? " composed" : " factorised"),
       {{"k", 384}, {"r", 256}, {"batch", B}, {"points", P}}, timed(step, 1, 10, 20.0));
}

diffusion::ShapeModelConfig shape_model(int64_t width, int64_t blocks, int64_t heads) {
  diffusion::ShapeModelConfig s;
  s.layout = paper_layout(384, 256, paper_field("shape"));
  s.width = width;
  s.blocks = blocks;
  s.heads = heads;
  return s;
}

diffusion::MotionModelConfig motion_model(int64_t width, int64_t blocks, int64_t heads) {
  diffusion::MotionModelConfig m;
  m.layout = paper_layout(384, 512, paper_field("motion"));
  m.shape_layout = paper_layout(384, 256, paper_field("shape"));
  m.window = 6;
  m.width = width;
  m.blocks = blocks;
  m.heads = heads;
  m.condition = "latent";  // the reference's 384-d condition
  return m;
}

void diffusion_step(torch::ScalarType type) {
  const auto sch = diffusion::Schedule::linear(500, 1e-4, 0.02);
  const int64_t B = 8;
  const std::string prec = type == torch::kBFloat16 ? " bf16" : " fp32";
  {
    const auto c = shape_model(256, 4, 4);
    torch::manual_seed(1);
    diffusion::ShapeTransformer net(c);
    net->set_compute_type(type);
    nn::use_threads_for(type, torch::kCPU);  // as the programs arrange their threads
    nn::FlatParameters flat({net->parameters()});  // as the trainers: AdamW over one flat buffer
    torch::optim::AdamW opt(flat.buffers(0), torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
    const auto x0 = torch::randn({B, formats::layout_size(c.layout)});
    auto step = [&] {
      const auto t = torch::randint(0, sch.steps, {B}, torch::kLong);
      auto loss = diffusion::x0_loss(net->forward(sch.q_sample(x0, t, torch::randn_like(x0)), t), x0);
      opt.zero_grad();
      loss.backward();
      opt.step();
    };
    emit("diffusion_train_step", "shape" + prec,
         {{"width", 256}, {"blocks", 4}, {"heads", 4}, {"batch", B}, {"feature", x0.size(1)},
          {"parameters", diffusion::count_parameters(c)}},
         timed(step, 2, 30, 10.0));
  }
  {
    const auto c = motion_model(256, 4, 4);
    torch::manual_seed(1);
    diffusion::MotionTransformer net(c);
    net->set_compute_type(type);
    nn::use_threads_for(type, torch::kCPU);  // as the programs arrange their threads
    nn::FlatParameters flat({net->parameters()});  // as the trainers: AdamW over one flat buffer
    torch::optim::AdamW opt(flat.buffers(0), torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
    const auto x0 = torch::randn({B, c.window, formats::layout_size(c.layout)});
    const auto cond = torch::randn({B, c.condition_dim()});
    auto step = [&] {
      const auto t = torch::randint(0, sch.steps, {B}, torch::kLong);
      auto loss = diffusion::x0_loss(net->forward(sch.q_sample(x0, t, torch::randn_like(x0)), t, cond), x0);
      opt.zero_grad();
      loss.backward();
      opt.step();
    };
    emit("diffusion_train_step", "motion" + prec,
         {{"width", 256}, {"blocks", 4}, {"heads", 4}, {"batch", B}, {"window", 6}, {"feature", x0.size(2)},
          {"condition", c.condition_dim()}, {"parameters", diffusion::count_parameters(c)}},
         timed(step, 2, 20, 10.0));
  }
}

void paper_forward() {
  torch::NoGradGuard ng;
  {
    const auto c = shape_model(1280, 32, 16);
    diffusion::ShapeTransformer net(c);
    net->eval();
    const auto x = torch::randn({1, formats::layout_size(c.layout)});
    const auto t = torch::full({1}, 250, torch::kLong);
    emit("paper_transformer_forward", "shape fp32",
         {{"width", 1280}, {"blocks", 32}, {"heads", 16}, {"batch", 1}, {"parameters", diffusion::count_parameters(c)}},
         timed([&] { net->forward(x, t); }, 1, 5, 10.0));
  }
  {
    const auto c = motion_model(1280, 32, 16);
    diffusion::MotionTransformer net(c);
    net->eval();
    const auto x = torch::randn({1, c.window, formats::layout_size(c.layout)});
    const auto cond = torch::randn({1, c.condition_dim()});
    const auto t = torch::full({1}, 250, torch::kLong);
    emit("paper_transformer_forward", "motion fp32",
         {{"width", 1280}, {"blocks", 32}, {"heads", 16}, {"batch", 1}, {"parameters", diffusion::count_parameters(c)}},
         timed([&] { net->forward(x, t, cond); }, 1, 3, 10.0));
  }
}

void ddim() {
  torch::NoGradGuard ng;
  const auto sch = diffusion::Schedule::linear(500, 1e-4, 0.02);
  const auto sc = shape_model(256, 4, 4);
  const auto mc = motion_model(256, 4, 4);
  diffusion::ShapeTransformer sn(sc);
  diffusion::MotionTransformer mn(mc);
  sn->eval();
  mn->eval();
  const int64_t count = 4, Ds = formats::layout_size(sc.layout), Dm = formats::layout_size(mc.layout);
  // fp32, and bf16 as `sample` runs under precision auto on a CPU with native bf16.
  for (auto type : {torch::kFloat32, torch::kBFloat16}) {
    for (int64_t steps : {500, 50}) {
      sn->set_compute_type(type);
      mn->set_compute_type(type);
      nn::use_threads_for(type, torch::kCPU);
      const auto st = sch.strided(steps);
      auto run = [&] {
        std::vector<torch::Generator> g1, g2;
        for (int64_t i = 0; i < count; ++i) {
          g1.push_back(diffusion::make_generator(i));
          g2.push_back(diffusion::make_generator(100 + i));
        }
        diffusion::Denoiser snet = [&](const torch::Tensor& x, int64_t t) {
          return sn->forward(x, torch::full({x.size(0)}, t, torch::kLong));
        };
        const auto shapes = diffusion::ddim_sample(sch, snet, diffusion::per_item_noise(g1, {Ds}), st);
        const auto cond = shapes.narrow(1, 0, mc.condition_dim()).contiguous();
        diffusion::Denoiser mnet = [&](const torch::Tensor& x, int64_t t) {
          return mn->forward(x, torch::full({x.size(0)}, t, torch::kLong), cond);
        };
        diffusion::ddim_sample(sch, mnet, diffusion::per_item_noise(g2, {mc.window, Dm}), st);
      };
      emit("ddim_sample", std::to_string(steps) + " steps" + (type == torch::kBFloat16 ? " bf16" : ""),
           {{"samples", count}, {"steps", steps}, {"shape_model", "256/4/4"}, {"motion_windows", 1},
            {"precision", type == torch::kBFloat16 ? "bf16" : "fp32"}},
           timed(run, 0, 3, steps == 500 ? 60.0 : 10.0));
    }
  }
  nn::use_threads_for(torch::kFloat32, torch::kCPU);
}

void extract() {
  torch::NoGradGuard ng;
  const nn::FieldConfig c = paper_field("shape");
  torch::manual_seed(1);
  dictionary::DictionaryNetwork net(nn::FieldMLP(c), 384, 256, 1e-3);
  const torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0);
  const torch::Tensor code = torch::randn({1, c.code_dim()}).mul_(0.01);
  const double macs = macs_per_point(c);
  // The network's cost per point on a clamped sphere SDF (the network's output enters with a
  // negligible weight), so the sparse path sees a real distance field.
  // bf16 as extract runs it (Dictionary::set_precision): every point in bf16, then the points
  // whose value is within `exact_band` again in float32.
  float exact_band = 0;
  meshing::SdfFunction field = [&](const float* xyz, int64_t n, float* out) {
    const int64_t chunk = 65536;
    for (int64_t s = 0; s < n; s += chunk) {
      const int64_t m = std::min(chunk, n - s);
      const torch::Tensor x = torch::from_blob(const_cast<float*>(xyz + 3 * s), {1, m, 3}, torch::kFloat32);
      torch::Tensor y = net->forward(code, coeffs, x, dictionary::EvalPath::kComposed).reshape({m});
      for (int64_t i = 0; i < m; ++i) {
        const float* p = xyz + 3 * (s + i);
        const float d = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 0.6f;
        out[s + i] = std::max(-0.1f, std::min(0.1f, d));
      }
      if (net->compute_type() == torch::kBFloat16) {
        const torch::Tensor near = torch::from_blob(out + s, {m}).abs().lt(exact_band).nonzero().view({-1});
        net->set_compute_type(torch::kFloat32);
        y.index_copy_(0, near, net->forward(code, coeffs, x.index_select(1, near), dictionary::EvalPath::kComposed).view({-1}));
        net->set_compute_type(torch::kBFloat16);
      }
      torch::from_blob(out + s, {m}).add_(y, 1e-7);
    }
  };
  for (auto type : {torch::kFloat32, torch::kBFloat16})
    for (int res : {64, 128, 256})
      for (bool sparse : {false, true}) {
        if (res == 256 && !sparse) continue;  // ~6 minutes here; the N = 128 row gives the rate
        if (type == torch::kBFloat16 && (res != 128 || sparse)) continue;  // extract: bf16 on dense grids only
        meshing::GridOptions opt;
        opt.resolution = res;
        opt.sparse = sparse;
        net->set_compute_type(type);
        nn::use_threads_for(type, torch::kCPU);
        exact_band = float(meshing::decision_bound(opt) + 0.03);  // extract's margin
        int64_t evals = 0;
        json t = timed(
            [&] {
              const auto g = meshing::evaluate_sdf(field, opt);
              evals = g.stats.evaluations;
            },
            0, 1, 0.0);
        emit("mesh_extract",
             std::string(sparse ? "sparse" : "dense") + " N=" + std::to_string(res) + (type == torch::kBFloat16 ? " bf16" : ""),
             {{"resolution", res}, {"network", "paper shape 512 x 8"}, {"evaluations", evals},
              {"dense_evaluations", int64_t(res) * res * res}},
             t, 2.0 * macs * double(evals));
      }
}

}  // namespace

int main(int argc, char** argv) {
  // DNF_BENCH_THREADS: threads for the matrix products (default: every core, as the programs).
  const char* th = std::getenv("DNF_BENCH_THREADS");
  nn::configure_threads(th ? std::atoi(th) : 0);
  std::set<std::string> only(argv + 1, argv + argc);
  auto want = [&](const std::string& n) { return only.empty() || only.count(n); };
  if (want("shape_mlp_step"))
    for (auto t : {torch::kFloat32, torch::kBFloat16}) field_step("shape", t);
  if (want("pose_mlp_step"))
    for (auto t : {torch::kFloat32, torch::kBFloat16}) field_step("motion", t);
  if (want("dict_ft_step"))
    for (auto t : {torch::kFloat32, torch::kBFloat16}) dict_step(t);
  if (want("diffusion_train_step"))
    for (auto t : {torch::kFloat32, torch::kBFloat16}) diffusion_step(t);
  nn::use_threads_for(torch::kFloat32, torch::kCPU);  // the rows below are float32
  if (want("paper_transformer_forward")) paper_forward();
  if (want("ddim_sample")) ddim();
  if (want("mesh_extract")) extract();
  return 0;
}
