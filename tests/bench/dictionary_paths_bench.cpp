// Dictionary network speed: fine-tuning steps/s and points/s (forward + backward) and
// evaluation points/s, factorised vs composed path, at the demo and paper sizes of the shape
// and motion dictionaries. Prints one JSON object.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "common/cli/preset.hpp"
#include "common/dictionary/network.hpp"

using namespace dnf::dictionary;
using nlohmann::json;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

FieldConfig config_of(const json& preset, const std::string& kind) {
  const auto& s = preset["shape_field"];
  const auto& m = preset["motion_field"];
  const bool shape = kind == "shape";
  const auto& f = shape ? s : m;
  json j = {{"kind", kind}, {"frequencies", f["frequencies"]}, {"width", f["width"]}, {"depth", f["depth"]},
            {"skip_layer", f["skip_layer"]}, {"output_dim", shape ? 1 : 3}, {"output", shape ? "tanh" : "offset"}};
  j["code_dims"] = shape ? json{s["code_dim"]} : json{s["code_dim"], m["code_dim"]};
  return FieldConfig::from_json(j, "bench");
}

// A field of the right sizes with torch's initialisation (the speed does not depend on the values).
dnf::nn::FieldMLP random_field(const FieldConfig& c) { return dnf::nn::FieldMLP(c); }

json measure(const std::string& preset_name, const std::string& kind, int64_t B, int64_t P, double budget) {
  const json preset = dnf::cli::load_preset(preset_name);
  const json& d = preset[kind + "_dict"];
  const FieldConfig c = config_of(preset, kind);
  torch::manual_seed(1);
  DictionaryNetwork net(random_field(c), d["k"].get<int64_t>(), d["r"].get<int64_t>(), 1e-3);
  torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0).repeat({B, 1}).requires_grad_(true);
  const torch::Tensor codes = torch::randn({B, c.code_dim()});
  const torch::Tensor x = torch::rand({B, P, 3}) * 2 - 1;
  std::vector<torch::Tensor> params = net->parameters();
  params.push_back(coeffs);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(1e-4));
  json out = {{"preset", preset_name}, {"kind", kind}, {"width", c.width}, {"k", d["k"]}, {"r", d["r"]},
              {"instances_per_step", B}, {"points_per_instance", P},
              {"auto_path_at_preset_points",
               choose_path(c.layer_shapes(), net->ranks(), net->r(), d["points_per_instance"].get<int64_t>()) ==
                       EvalPath::kComposed
                   ? "composed"
                   : "factorised"}};
  for (EvalPath path : {EvalPath::kFactorised, EvalPath::kComposed}) {
    const std::string name = path == EvalPath::kComposed ? "composed" : "factorised";
    // Training steps.
    int64_t steps = 0;
    const double t0 = now();
    do {
      adam.zero_grad();
      net->forward(codes, coeffs, x, path).abs().mean().backward();
      adam.step();
      ++steps;
    } while (now() - t0 < budget);
    const double train_s = now() - t0;
    // Evaluation (no grad).
    int64_t evals = 0;
    const double t1 = now();
    {
      torch::NoGradGuard ng;
      do {
        net->forward(codes, coeffs, x, path);
        ++evals;
      } while (now() - t1 < budget / 2);
    }
    const double eval_s = now() - t1;
    out[name] = {{"train_steps_per_second", steps / train_s},
                 {"train_points_per_second", double(steps * B * P) / train_s},
                 {"eval_points_per_second", double(evals * B * P) / eval_s}};
  }
  return out;
}

}  // namespace

int main() {
  torch::set_num_threads(1);
  const double t0 = now();
  json runs = json::array();
  // Demo: the preset's points per instance. Paper: fewer points per step than the preset's
  // 25,000 / 20,000 so the bench stays short on a CPU; points/s is what to compare.
  runs.push_back(measure("demo", "shape", 4, 4000, 1.5));
  runs.push_back(measure("demo", "motion", 4, 2000, 1.5));
  runs.push_back(measure("paper", "shape", 2, 2000, 3.0));
  runs.push_back(measure("paper", "motion", 1, 1000, 3.0));
  json out = {{"bench", "dictionary_paths"}, {"threads", 1}, {"runs", runs}, {"seconds", now() - t0}};
  std::cout << out.dump() << std::endl;
  return 0;
}
