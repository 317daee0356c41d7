// Training throughput of the shape and motion fields (one Adam step = forward + backward +
// update on B sequences x P points [x T frames]) at the demo and paper sizes, as points/s and
// achieved GFLOP/s, next to a measured float32 matmul peak of this machine.
// Usage: nn_fit_bench [PRESET...] (default: demo paper). Prints one JSON object.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "common/cli/preset.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"

using namespace dnf;
using nlohmann::json;

namespace {
double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Multiply-adds per point of one forward pass (code shares are per instance, not counted).
double macs_per_point(const nn::FieldConfig& c) {
  double m = 0;
  for (int64_t l = 0; l < c.num_layers(); ++l) {
    int64_t in = c.layer_in(l);
    if (l == 0 || (c.has_skip() && l == c.skip_layer)) in -= c.code_dim();
    m += static_cast<double>(in) * c.layer_out(l);
  }
  return m;
}

double evals_estimate(const nn::FieldConfig& c, int64_t evals) { return 6.0 * macs_per_point(c) * evals; }

double matmul_peak(torch::ScalarType type = torch::kFloat32) {
  const int64_t n = 1024;
  torch::Tensor a = torch::randn({n, n}).to(type), b = torch::randn({n, n}).to(type);
  torch::mm(a, b);
  double best = 0;
  for (int rep = 0; rep < 5; ++rep) {
    const double t0 = seconds();
    torch::Tensor c = torch::mm(a, b);
    const double dt = seconds() - t0;
    best = std::max(best, 2.0 * n * n * n / dt / 1e9);
  }
  return best;
}

json bench(const std::string& preset, const std::string& kind, double budget_s, torch::ScalarType type) {
  const json all = cli::load_preset(preset);
  const json s = all[kind == "shape" ? "shape_field" : "motion_field"];
  const int64_t Ls = all["shape_field"]["code_dim"];
  nn::FieldConfig c;
  c.kind = kind;
  c.code_dims = kind == "shape" ? std::vector<int64_t>{Ls} : std::vector<int64_t>{Ls, s["code_dim"].get<int64_t>()};
  c.frequencies = s["frequencies"];
  c.width = s["width"];
  c.depth = s["depth"];
  c.skip_layer = s["skip_layer"];
  c.output_dim = kind == "shape" ? 1 : 3;
  c.output = kind == "shape" ? "tanh" : "offset";
  const int64_t T = kind == "shape" ? 1 : all["frames"].get<int64_t>();
  int64_t B = s["batch_sequences"], P = s["points_per_sequence"];
  // Paper batches do not fit a CPU step in a reasonable time: measure a slice of the batch
  // (throughput per point is what is reported; it barely depends on the batch at this size).
  const int64_t cap = 16384;
  while (B * P * T > cap && B > 1) B /= 2;
  while (B * P * T > cap && P > 256) P /= 2;
  torch::manual_seed(1);
  nn::FieldMLP net(c);
  net->set_compute_type(type);
  torch::Tensor codes = torch::randn({B, T, c.code_dim()}).requires_grad_(true);
  torch::optim::Adam adam({net->parameters()}, torch::optim::AdamOptions(5e-4));
  adam.param_groups()[0].params().push_back(codes);
  torch::Tensor x = torch::rand({B, P, 3}) * 2 - 1;
  torch::Tensor y = torch::rand({B, T, P, c.output_dim});
  auto step = [&] {
    adam.zero_grad();
    torch::Tensor out = net->forward(codes, nn::positional_encoding(x, c.frequencies));
    torch::Tensor loss = (out - y).abs().mean();
    loss.backward();
    adam.step();
  };
  if (evals_estimate(c, B * P * T) < 2e11) step();  // warm-up unless a step is slow
  int steps = 0;
  const double t0 = seconds();
  do {
    step();
    ++steps;
  } while (seconds() - t0 < budget_s && steps < 50);
  const double dt = (seconds() - t0) / steps;
  const double evals = static_cast<double>(B) * P * T;
  const double flops = 6.0 * macs_per_point(c) * evals;  // forward 2 MAC, backward 4 MAC
  return {{"preset", preset},          {"field", kind},
          {"width", c.width},          {"input_dim", c.input_dim()},
          {"batch_sequences", B},      {"points_per_sequence", P},
          {"frames", T},               {"seconds_per_step", dt},
          {"precision", type == torch::kBFloat16 ? "bf16" : "fp32"},
          {"points_per_second", evals / dt}, {"gflops", flops / dt / 1e9}};
}
}  // namespace

int main(int argc, char** argv) {
  nn::configure_threads(0);
  std::vector<std::string> presets;
  for (int i = 1; i < argc; ++i) presets.push_back(argv[i]);
  if (presets.empty()) presets = {"demo", "paper"};
  json out = {{"bench", "nn_fit"}, {"threads", static_cast<int>(std::thread::hardware_concurrency())}};
  out["matmul_peak_gflops"] = matmul_peak();
  out["matmul_peak_bf16_gflops"] = matmul_peak(torch::kBFloat16);  // whether bf16 would pay off
  json runs = json::array();
  for (const auto& p : presets)
    for (const char* kind : {"shape", "motion"})
      for (auto type : {torch::kFloat32, torch::kBFloat16}) runs.push_back(bench(p, kind, p == "paper" ? 6.0 : 3.0, type));
  out["runs"] = runs;
  std::cout << out.dump() << std::endl;
}
