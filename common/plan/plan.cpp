// The cost planner (see plan.hpp).
#include "common/plan/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <torch/torch.h>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/diffusion/transformer.hpp"
#include "common/formats/token_layout.hpp"
#include "common/io/error.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/field.hpp"
#include "common/nn/fit_common.hpp"
#include "common/nn/microbatch.hpp"

namespace dnf::plan {

using nlohmann::json;

const std::vector<Gpu>& gpus() {
  // Dense peak rates (TFLOP/s): float32 without tensor cores, bfloat16 with them.
  static const std::vector<Gpu> g = {{"H100", 67, 989}, {"H200", 67, 989}, {"A100", 19.5, 312},
                                     {"L40S", 91.6, 362}, {"RTX4090", 82.6, 165}, {"V100", 15.7, 0}};
  return g;
}

namespace {

formats::FieldConfig field_config(const json& preset, const std::string& kind) {
  const json& s = preset.at("shape_field");
  const json& m = preset.at("motion_field");
  const json& f = kind == "shape" ? s : m;
  formats::FieldConfig c;
  c.kind = kind;
  c.code_dims = kind == "shape" ? std::vector<int64_t>{s.at("code_dim")} : std::vector<int64_t>{s.at("code_dim"), m.at("code_dim")};
  c.frequencies = f.at("frequencies");
  c.width = f.at("width");
  c.depth = f.at("depth");
  c.skip_layer = f.at("skip_layer");
  c.output_dim = kind == "shape" ? 1 : 3;
  c.output = kind == "shape" ? "tanh" : "offset";
  c.validate("preset");
  return c;
}

double field_macs(const formats::FieldConfig& c) {
  double m = 0;
  for (const auto& l : c.layer_shapes()) m += double(l.in) * double(l.out);
  return m;
}

// FLOP/s of forward + backward + Adam of the field network at the preset's width, measured.
double time_field(const formats::FieldConfig& c, torch::ScalarType compute, int64_t frames, double budget_s) {
  torch::manual_seed(1);
  nn::FieldMLP net(c);
  net->set_compute_type(compute);
  nn::use_threads_for(compute, torch::kCPU);  // as fit-shape/fit-motion arrange their threads
  const int64_t points = std::max<int64_t>(256, 16384 / frames);
  torch::Tensor code = torch::randn({1, frames, c.code_dim()}) * 0.1;
  const torch::Tensor x = torch::rand({1, points, 3}) * 2 - 1;
  const torch::Tensor enc = nn::positional_encoding(x, c.frequencies);
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-4));
  auto step = [&] {
    adam.zero_grad();
    net->forward(code, enc).abs().mean().backward();
    adam.step();
  };
  step();  // warm-up
  int64_t n = 0;
  const double t0 = cli::now_seconds();
  do {
    step();
    ++n;
  } while (cli::now_seconds() - t0 < budget_s);
  const double seconds = (cli::now_seconds() - t0) / double(n);
  nn::use_threads_for(torch::kFloat32, torch::kCPU);
  return 6.0 * field_macs(c) * double(points * frames) / seconds;
}

// The transformer of a diffusion section at the preset's width, precision and batch (at most
// ~20 GFLOP per timed step, so the paper's models time one example), FLOP/s of forward +
// backward (the optimiser step is per parameter, small next to it).
template <class Net, class Config>
double time_transformer(const Config& cfg, torch::ScalarType compute, int64_t batch, double flops_per_example,
                        double budget_s, int64_t cond_dim) {
  batch = std::clamp<int64_t>(int64_t(2e10 / std::max(flops_per_example, 1.0)), 1, std::max<int64_t>(batch, 1));
  torch::manual_seed(1);
  Net net(cfg);
  net->set_compute_type(compute);
  nn::use_threads_for(compute, torch::kCPU);  // as train-shape/train-motion arrange their threads
  const int64_t D = formats::layout_size(cfg.layout);
  auto step = [&] {
    net->zero_grad();
    torch::Tensor out;
    if constexpr (std::is_same_v<Config, diffusion::MotionModelConfig>)
      out = net->forward(torch::randn({batch, cfg.window, D}), torch::zeros({batch}, torch::kLong),
                         torch::randn({batch, cond_dim}));
    else
      out = net->forward(torch::randn({batch, D}), torch::zeros({batch}, torch::kLong));
    out.pow(2).mean().backward();
  };
  step();
  int64_t n = 0;
  const double t0 = cli::now_seconds();
  do {
    step();
    ++n;
  } while (cli::now_seconds() - t0 < budget_s);
  const double seconds = (cli::now_seconds() - t0) / double(n);
  nn::use_threads_for(torch::kFloat32, torch::kCPU);
  return flops_per_example * double(batch) / seconds;
}

int64_t ceil_div(int64_t a, int64_t b) { return (a + b - 1) / std::max<int64_t>(b, 1); }

}  // namespace

std::vector<StageCost> plan_costs(const PlanOptions& o) {
  nn::configure_threads(o.threads);
  const json preset = cli::load_preset(o.preset);
  const auto gpu_it = std::find_if(gpus().begin(), gpus().end(), [&](const Gpu& g) { return g.name == o.gpu; });
  if (gpu_it == gpus().end()) {
    std::string names;
    for (const auto& g : gpus()) names += (names.empty() ? "" : ", ") + g.name;
    throw UsageError("--gpu " + o.gpu + ": not a GPU this planner knows", "use one of " + names);
  }
  const double budget = nn::memory_budget_bytes(o.memory_gb);
  const int64_t I = o.sequences, T = preset.at("frames");
  std::vector<StageCost> out;
  const torch::Device cpu(torch::kCPU);

  // The fields and their dictionaries.
  for (const std::string kind : {"shape", "motion"}) {
    const json& s = preset.at(kind + "_field");
    const formats::FieldConfig c = field_config(preset, kind);
    const torch::ScalarType compute = nn::compute_type_for(s.at("precision"), cpu);
    const int64_t frames = kind == "motion" ? T : 1;
    cli::info("timing the " + kind + " field at width " + std::to_string(c.width));
    const double rate = time_field(c, compute, frames, o.timing_seconds);
    const double macs = field_macs(c);
    int64_t params = 0;
    for (const auto& l : c.layer_shapes()) params += l.in * l.out + l.out;
    const int64_t P = s.at("points_per_sequence"), B = std::min<int64_t>(s.at("batch_sequences").get<int64_t>(), I);
    const double row_bytes = nn::detail::field_bytes_per_row(c, compute);
    const double codes = double(I) * double(kind == "motion" ? T * c.code_dims[1] : c.code_dims[0]);
    const double fixed = 16.0 * (double(params) + codes);
    const int64_t rows = B * frames * P;
    StageCost f;
    f.stage = "fit-" + kind;
    f.parameters = params;
    f.epochs = s.at("epochs");
    f.steps_per_epoch = ceil_div(I, B);
    f.flops_per_epoch = 6.0 * macs * double(I * frames * P);
    f.micro_batches = ceil_div(rows, nn::rows_for_budget(budget, fixed, row_bytes));
    f.step_bytes = fixed + row_bytes * double(ceil_div(rows, f.micro_batches));
    f.machine_flops = rate;
    f.precision = compute == torch::kBFloat16 ? "bf16" : "fp32";
    out.push_back(f);

    const json& d = preset.at(kind + "_dict");
    const int64_t k = d.at("k"), r = d.at("r");
    const int64_t instances = kind == "motion" ? I * T : I, Pd = d.at("points_per_instance");
    const int64_t Bd = std::min<int64_t>(d.at("batch_instances").get<int64_t>(), instances);
    double compose = 0;
    const auto ranks = c.kept_ranks(k);
    const auto shapes = c.layer_shapes();
    int64_t dict_params = 0;
    for (size_t l = 0; l < shapes.size(); ++l) {
      compose += double(shapes[l].out) * double(shapes[l].in) * double(ranks[l] + r);
      dict_params += (shapes[l].out + shapes[l].in) * r;
    }
    const int64_t coeffs = instances * formats::layout_size(formats::token_layout(c, k, r));
    StageCost dc;
    dc.stage = "svd-compress " + kind;
    dc.parameters = dict_params + coeffs;
    dc.epochs = d.at("epochs");
    dc.steps_per_epoch = ceil_div(instances, Bd);
    // Composed path: each instance's weights once per step, then every point through them.
    dc.flops_per_epoch = 6.0 * (macs * double(instances * Pd) + compose * double(instances));
    const double dfixed = 16.0 * double(dict_params + coeffs) + 12.0 * macs * double(Bd);
    dc.micro_batches = ceil_div(Bd * Pd, nn::rows_for_budget(budget, dfixed, nn::detail::field_bytes_per_row(c, torch::kFloat32)));
    dc.step_bytes = dfixed + nn::detail::field_bytes_per_row(c, torch::kFloat32) * double(ceil_div(Bd * Pd, dc.micro_batches));
    // The fine-tuning's products run like the field's in the dictionary's own precision.
    const torch::ScalarType dcompute = nn::compute_type_for(d.at("precision"), cpu);
    const double ratio = dcompute == compute ? 1.0 : (dcompute == torch::kBFloat16 ? 2.0 : 0.5);
    dc.machine_flops = rate * ratio;
    dc.precision = dcompute == torch::kBFloat16 ? "bf16" : "fp32";
    out.push_back(dc);
  }

  // The diffusion transformers over the dictionaries' feature layouts.
  const formats::FieldConfig sc = field_config(preset, "shape"), mc = field_config(preset, "motion");
  const formats::TokenLayout sl = formats::token_layout(sc, preset["shape_dict"]["k"], preset["shape_dict"]["r"]);
  const formats::TokenLayout ml = formats::token_layout(mc, preset["motion_dict"]["k"], preset["motion_dict"]["r"]);
  for (const bool motion : {false, true}) {
    const json& s = preset.at(motion ? "motion_diffusion" : "shape_diffusion");
    StageCost t;
    t.stage = motion ? "train-motion" : "train-shape";
    t.epochs = s.at("epochs");
    const torch::ScalarType tcompute = nn::compute_type_for(s.at("precision"), cpu);
    t.precision = tcompute == torch::kBFloat16 ? "bf16" : "fp32";
    const int64_t B = s.at("batch");
    double flops = 0, per_example = 0;
    int64_t examples = I;
    if (!motion) {
      diffusion::ShapeModelConfig cfg;
      cfg.layout = sl;
      cfg.width = s.at("width");
      cfg.blocks = s.at("blocks");
      cfg.heads = s.at("heads");
      t.parameters = diffusion::count_parameters(cfg);
      flops = 6.0 * double(t.parameters) * double(sl.size() + 1);
      per_example = diffusion::bytes_per_example(cfg);
      cli::info("timing the shape prior at width " + std::to_string(cfg.width));
      t.machine_flops = time_transformer<diffusion::ShapeTransformer>(cfg, tcompute, B, flops, o.timing_seconds, 0);
    } else {
      diffusion::MotionModelConfig cfg;
      cfg.layout = ml;
      cfg.shape_layout = sl;
      cfg.window = s.at("window");
      cfg.width = s.at("width");
      cfg.blocks = s.at("blocks");
      cfg.heads = s.at("heads");
      cfg.condition = s.at("condition");
      t.parameters = diffusion::count_parameters(cfg);
      flops = 6.0 * double(t.parameters) * double(cfg.window * (int64_t(ml.size()) + 1));
      per_example = diffusion::bytes_per_example(cfg);
      examples = I * std::max<int64_t>(0, T - cfg.window + 1) * (s.at("reverse").get<bool>() ? 2 : 1);
      cli::info("timing the motion prior at width " + std::to_string(cfg.width));
      t.machine_flops = time_transformer<diffusion::MotionTransformer>(cfg, tcompute, B, flops, o.timing_seconds,
                                                                     cfg.condition_dim());
    }
    t.steps_per_epoch = ceil_div(examples, B);
    t.flops_per_epoch = flops * double(t.steps_per_epoch * B);
    const double fixed = 16.0 * double(t.parameters);
    t.micro_batches = ceil_div(B, nn::rows_for_budget(budget, fixed, per_example));
    t.step_bytes = fixed + per_example * double(ceil_div(B, t.micro_batches));
    out.push_back(t);
  }
  for (auto& c : out) {
    const double total = c.flops_per_epoch * double(c.epochs);
    c.machine_seconds = c.machine_flops > 0 ? total / c.machine_flops : 0;
    const double peak = (c.precision == "bf16" && gpu_it->bf16_tflops > 0 ? gpu_it->bf16_tflops : gpu_it->fp32_tflops) * 1e12;
    c.gpu_seconds = total / (peak * o.gpu_efficiency);
  }
  return out;
}

json plan_json(const std::vector<StageCost>& costs, const PlanOptions& o) {
  json stages = json::array();
  for (const auto& c : costs)
    stages.push_back({{"stage", c.stage}, {"parameters", c.parameters}, {"epochs", c.epochs},
                      {"steps_per_epoch", c.steps_per_epoch}, {"flops_per_epoch", c.flops_per_epoch},
                      {"micro_batches", c.micro_batches}, {"step_bytes", c.step_bytes}, {"precision", c.precision},
                      {"machine_flops", c.machine_flops}, {"machine_seconds", c.machine_seconds},
                      {"gpu_seconds", c.gpu_seconds}});
  return {{"preset", o.preset}, {"sequences", o.sequences}, {"gpu", o.gpu}, {"gpu_efficiency", o.gpu_efficiency},
          {"stages", stages}};
}

namespace {
std::string duration(double s) {
  char b[32];
  if (s < 120) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 7200) std::snprintf(b, sizeof b, "%.0f min", s / 60);
  else if (s < 3 * 86400) std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  else std::snprintf(b, sizeof b, "%.1f days", s / 86400);
  return b;
}
}  // namespace

std::string plan_table(const std::vector<StageCost>& costs, const PlanOptions& o) {
  std::string t = "| stage | parameters | epochs x steps | TFLOP per epoch | step memory (micro-batches) | here (GFLOP/s) | " +
                  o.gpu + " |\n|---|---|---|---|---|---|---|\n";
  double here = 0, gpu = 0;
  for (const auto& c : costs) {
    char row[320];
    std::snprintf(row, sizeof row, "| %s | %.1fM | %lld x %lld | %.3g | %s (%lld) | %s (%.0f %s) | %s |\n", c.stage.c_str(),
                  c.parameters / 1e6, (long long)c.epochs, (long long)c.steps_per_epoch, c.flops_per_epoch / 1e12,
                  nn::format_bytes(c.step_bytes).c_str(), (long long)c.micro_batches, duration(c.machine_seconds).c_str(),
                  c.machine_flops / 1e9, c.precision.c_str(), duration(c.gpu_seconds).c_str());
    t += row;
    here += c.machine_seconds;
    gpu += c.gpu_seconds;
  }
  t += "| all | | | | | " + duration(here) + " | " + duration(gpu) + " |\n";
  return t;
}

}  // namespace dnf::plan
