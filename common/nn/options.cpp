// Trainer command-line options (see options.hpp).
#include "common/nn/options.hpp"

namespace dnf::nn {

void add_checkpoint_options(cli::Program& prog, CheckpointOptions& opts) {
  auto& app = prog.app();
  app.add_option("--checkpoint", opts.path, "Checkpoint file (default: OUTPUT.ckpt)")->type_name("PATH");
  app.add_option("--checkpoint-every", opts.every, "Also write the checkpoint every N epochs (0 = only on interrupt)")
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

}  // namespace dnf::nn
