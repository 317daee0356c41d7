// Command-line options shared by the libtorch trainers, in a torch-free header so stage
// main.cpp files compile fast: checkpointing (--checkpoint, --checkpoint-every, --resume) and
// --device. checkpoint.hpp and device.hpp include this.
#pragma once
#include <cstdint>
#include <string>

#include "common/cli/program.hpp"

namespace dnf::nn {

struct CheckpointOptions {
  std::string path;              // --checkpoint PATH; empty = "<output>.ckpt"
  int64_t every = 0;             // --checkpoint-every N: also write one every N epochs (0 = off)
  bool resume = false;           // --resume: continue from the checkpoint
  double explode_factor = 1e3;   // a step loss above factor * best epoch loss counts as diverged
};

// Adds --checkpoint, --checkpoint-every and --resume to the program.
void add_checkpoint_options(cli::Program& prog, CheckpointOptions& opts);

// opts.path, else output + ".ckpt" (output "-": "<program name>.ckpt" in the current folder).
std::string checkpoint_path(const CheckpointOptions& opts, const std::string& output);

// Adds `--device SPEC` (default "auto") to the program; `spec` receives the value.
void add_device_option(cli::Program& prog, std::string& spec);

}  // namespace dnf::nn
