// Diffusion transformers on the CPU: training steps/s (demo sizes from the demo preset; the
// paper width with a few blocks, extrapolated to 32 blocks) and sampling time per sequence vs
// DDIM steps. Prints one JSON object.
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "common/cli/preset.hpp"
#include "common/diffusion/ddim.hpp"
#include "common/diffusion/transformer.hpp"

using namespace dnf::diffusion;
using nlohmann::json;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Feature layouts as svd-compress makes them: code + 9 layers of (k_l + r).
TokenLayout layout(int64_t code, const std::vector<int64_t>& lengths) {
  TokenLayout l{{"code", code}};
  for (size_t i = 0; i < lengths.size(); ++i) l.push_back({"layer" + std::to_string(i), lengths[i]});
  return l;
}

template <class Step>
double steps_per_second(Step step, int warmup, double budget) {
  for (int i = 0; i < warmup; ++i) step();
  int n = 0;
  const double t0 = now();
  do {
    step();
    ++n;
  } while (now() - t0 < budget);
  return n / (now() - t0);
}
}  // namespace

int main() {
  torch::set_num_threads(1);
  torch::manual_seed(0);
  const json demo = dnf::cli::load_preset("demo");
  const json sd = demo["shape_diffusion"], md = demo["motion_diffusion"];
  // Demo feature sizes (code 64 / 32, k 48, r 32 on width-128 fields).
  const TokenLayout shape_l = layout(64, {80, 80, 80, 57, 80, 80, 80, 80, 33});
  const TokenLayout motion_l = layout(32, {80, 80, 80, 80, 80, 80, 80, 80, 35});
  const int64_t Ds = layout_size(shape_l), Dm = layout_size(motion_l);
  const Schedule sch = Schedule::linear(sd["timesteps"].get<int64_t>(), sd["beta_start"].get<double>(), sd["beta_end"].get<double>());
  json out = {{"threads_torch", 1}};

  auto train_shape = [&](ShapeModelConfig c, int64_t batch, double budget) {
    ShapeTransformer net(c);
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
    auto x0 = torch::randn({batch, layout_size(c.layout)});
    auto step = [&] {
      auto t = torch::randint(0, sch.steps, {batch}, torch::kLong);
      auto loss = x0_loss(net->forward(sch.q_sample(x0, t, torch::randn_like(x0)), t), x0);
      opt.zero_grad();
      loss.backward();
      opt.step();
    };
    return json{{"parameters", count_parameters(c)}, {"batch", batch}, {"steps_per_s", steps_per_second(step, 1, budget)}};
  };
  auto train_motion = [&](MotionModelConfig c, int64_t batch, double budget) {
    MotionTransformer net(c);
    torch::optim::AdamW opt(net->parameters(), torch::optim::AdamWOptions(1e-4).weight_decay(0.01));
    auto x0 = torch::randn({batch, c.window, layout_size(c.layout)});
    auto cond = torch::randn({batch, c.condition_dim()});
    auto step = [&] {
      auto t = torch::randint(0, sch.steps, {batch}, torch::kLong);
      auto loss = x0_loss(net->forward(sch.q_sample(x0, t, torch::randn_like(x0)), t, cond), x0);
      opt.zero_grad();
      loss.backward();
      opt.step();
    };
    return json{{"parameters", count_parameters(c)}, {"batch", batch}, {"steps_per_s", steps_per_second(step, 1, budget)}};
  };

  ShapeModelConfig sc;
  sc.layout = shape_l;
  sc.width = sd["width"];
  sc.blocks = sd["blocks"];
  sc.heads = sd["heads"];
  out["demo_shape_train"] = train_shape(sc, sd["batch"].get<int64_t>(), 4.0);
  MotionModelConfig mc;
  mc.layout = motion_l;
  mc.shape_layout = shape_l;
  mc.window = md["window"];
  mc.width = md["width"];
  mc.blocks = md["blocks"];
  mc.heads = md["heads"];
  mc.condition = md["condition"];
  out["demo_motion_train"] = train_motion(mc, md["batch"].get<int64_t>(), 6.0);

  // Paper width (1280, 16 heads) with paper features, 1 block and batch 8; a step's cost grows
  // linearly with blocks and batch, so this gives an estimate for 32 blocks x batch 72.
  {
    ShapeModelConfig pc;
    pc.layout = layout(384, {640, 640, 640, 333, 640, 640, 640, 640, 257});
    pc.width = 1280;
    pc.heads = 16;
    pc.blocks = 1;
    json r = train_shape(pc, 8, 8.0);
    const double s1 = 1.0 / r["steps_per_s"].get<double>();
    pc.blocks = 32;
    r["blocks"] = 1;
    r["estimated_seconds_per_step_32_blocks_batch_72"] = s1 * 32 * 72 / 8;
    r["paper_parameters"] = count_parameters(pc);
    out["paper_width_shape_train"] = r;
  }

  // Sampling: one demo sequence of 16 frames (shape + 4 out-painting passes) vs DDIM steps.
  {
    ShapeTransformer sn(sc);
    MotionTransformer mn(mc);
    sn->eval();
    mn->eval();
    json rows = json::array();
    for (int64_t steps : {10, 50, 100}) {
      const auto st = sch.strided(steps);
      const int64_t count = 2;
      const double t0 = now();
      std::vector<torch::Generator> g1, g2;
      for (int64_t i = 0; i < count; ++i) g1.push_back(make_generator(i)), g2.push_back(make_generator(100 + i));
      Denoiser snet = [&](const torch::Tensor& x, int64_t t) { return sn->forward(x, torch::full({x.size(0)}, t, torch::kLong)); };
      auto shapes = ddim_sample(sch, snet, per_item_noise(g1, {Ds}), st);
      Denoiser mnet = [&](const torch::Tensor& x, int64_t t) {
        return mn->forward(x, torch::full({x.size(0)}, t, torch::kLong), shapes);
      };
      outpaint_sample(sch, mnet, mc.window, Dm, 16, 2, st, g2);
      rows.push_back({{"ddim_steps", steps}, {"frames", 16}, {"seconds_per_sequence", (now() - t0) / count}});
    }
    out["demo_sampling"] = rows;
  }
  std::cout << out.dump() << std::endl;
}
