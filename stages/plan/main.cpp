// plan: what a preset's training costs, per stage, before a run is submitted (the work is in
// common/plan/plan.cpp).
#include <iostream>

#include "common/cli/program.hpp"
#include "common/plan/plan.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "plan", "Estimate each training stage's parameters, FLOPs per epoch, step memory and time, here and on a GPU.",
      "a preset (name or JSON file); times a few steps of each stage's networks on this machine",
      "a table (or JSON with --json) on stdout", "plan paper --gpu A100 --sequences 700");
  dnf::plan::PlanOptions o;
  bool as_json = false;
  std::string gpus;
  for (const auto& g : dnf::plan::gpus()) gpus += (gpus.empty() ? "" : ", ") + g.name;
  prog.app().add_option("preset", o.preset, "Preset: paper, demo, tiny or a JSON file")->capture_default_str();
  prog.app().add_option("--sequences", o.sequences, "Training sequences")->check(CLI::Range(int64_t(1), int64_t(10000000)))->capture_default_str();
  prog.app().add_option("--memory", o.memory_gb, "Step memory budget in GB (0 = this machine's, as the trainers choose)")
      ->check(CLI::Range(0.0, 1e6))->capture_default_str();
  prog.app().add_option("--gpu", o.gpu, "GPU to estimate for: " + gpus)->capture_default_str();
  prog.app().add_option("--gpu-efficiency", o.gpu_efficiency, "Fraction of the GPU's peak a step reaches")
      ->check(CLI::Range(0.01, 1.0))->capture_default_str();
  prog.app().add_option("--timing-seconds", o.timing_seconds, "Seconds of timed steps per workload on this machine")
      ->check(CLI::Range(0.1, 600.0))->capture_default_str();
  prog.app().add_flag("--json", as_json, "Print JSON instead of a table");
  prog.add_threads();
  return prog.run(argc, argv, [&] {
    o.threads = prog.common().threads;
    const auto costs = dnf::plan::plan_costs(o);
    if (as_json) std::cout << dnf::plan::plan_json(costs, o).dump(2) << "\n";
    else std::cout << dnf::plan::plan_table(costs, o);
  });
}
