// The cost planner: what each training stage of a preset costs before it is submitted, from the
// preset alone: parameters, FLOPs per epoch, the memory of one step at the micro-batch the
// budget allows, and the time on this machine (from a few timed steps of the stage's own
// networks at the preset's sizes) and on a named GPU (from its peak rate). Torch-free header.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dnf::plan {

struct PlanOptions {
  std::string preset = "paper";
  int64_t sequences = 700;        // training sequences (DeformingThings4D's train split)
  double memory_gb = 0;           // step budget (0: this machine's, as the trainers choose)
  std::string gpu = "H100";       // a GPU of gpus()
  double gpu_efficiency = 0.4;    // fraction of the peak a training step reaches
  double timing_seconds = 2.0;    // per measured workload on this machine
  int threads = 0;
};

struct StageCost {
  std::string stage;              // "fit-shape", ...
  int64_t parameters = 0;
  double flops_per_epoch = 0;
  int64_t epochs = 0, steps_per_epoch = 0;
  int64_t micro_batches = 1;      // per step, at the budget
  double step_bytes = 0;          // memory of one step (parameters, optimiser state, one micro-batch)
  double machine_flops = 0;       // achieved FLOP/s here for this stage's workload
  double machine_seconds = 0, gpu_seconds = 0;
  std::string precision;          // "fp32" | "bf16"
};

struct Gpu {
  std::string name;
  double fp32_tflops, bf16_tflops;
};
const std::vector<Gpu>& gpus();

std::vector<StageCost> plan_costs(const PlanOptions& opts);
nlohmann::json plan_json(const std::vector<StageCost>& costs, const PlanOptions& opts);
std::string plan_table(const std::vector<StageCost>& costs, const PlanOptions& opts);

}  // namespace dnf::plan
