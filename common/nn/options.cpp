// Trainer command-line options (see options.hpp).
#include "common/nn/options.hpp"

#include "common/nn/ranks.hpp"

namespace dnf::nn {

void add_checkpoint_options(cli::Program& prog, CheckpointOptions& opts) {
  prog.set_resumable();
  auto& app = prog.app();
  app.add_option("--checkpoint", opts.path, "Checkpoint file (default: OUTPUT.ckpt)")->type_name("PATH");
  app.add_option("--checkpoint-every", opts.every, "Also write the checkpoint every N epochs (0 = only on interrupt)")
      ->check(CLI::Range(int64_t(0), int64_t(10000000)))
      ->capture_default_str();
  app.add_flag("--resume", opts.resume, "Continue from the checkpoint (same inputs, seed and threads)");
}

std::string checkpoint_path(const CheckpointOptions& opts, const std::string& output) {
  if (!opts.path.empty()) return opts.path;
  if (output.empty() || output == "-") return cli::program_name() + ".ckpt";
  return output + ".ckpt";
}

void add_device_option(cli::Program& prog, std::string& spec) {
  if (spec.empty()) spec = "auto";
  prog.app()
      .add_option("--device", spec, "Where to compute: auto (CUDA if available), cpu, cuda, cuda:N")
      ->capture_default_str();
}

void add_scale_options(cli::Program& prog, ScaleOptions& opts) {
  auto& app = prog.app();
  app.add_option("--memory", opts.memory_gb,
                 "Memory budget of one training step in GB: the step is split into micro-batches that fit "
                 "(0 = the device's memory with a margin)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--chunk", opts.chunk_rows,
                 "Rows (point evaluations, or examples) per micro-batch; 0 = chosen from --memory")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 40))
      ->capture_default_str();
  app.add_option("--nproc", opts.nproc,
                 "Data-parallel ranks to start on this machine (torchrun or srun start ranks themselves)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--dist-timeout", opts.dist_timeout, "Seconds to wait for the other ranks before failing")
      ->check(CLI::Range(1.0, 86400.0))
      ->capture_default_str();
  prog.set_launcher([&prog, &opts]() -> int {
    // Ranks started by us (or by torchrun/srun) do the work themselves.
    if (opts.nproc <= 1 || rank_info_from_environment().distributed()) return -1;
    return launch_local_ranks(opts.nproc, prog.argv(), 30.0);
  });
}

}  // namespace dnf::nn
