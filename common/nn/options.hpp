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

// Adds `--device NAME` (default "auto") to the program; `spec` receives the value.
void add_device_option(cli::Program& prog, std::string& spec);

// How a training step is spread: over micro-batches in bounded memory, and over ranks.
struct ScaleOptions {
  double memory_gb = 0;      // --memory: budget for one step (0 = what the device has, with a margin)
  int64_t chunk_rows = 0;    // --chunk: point evaluations (or examples) per micro-batch (0 = from the budget)
  int nproc = 1;             // --nproc: local ranks this program starts (1 = just this process)
  double dist_timeout = 120; // --dist-timeout: seconds for rendezvous and each collective
};

// Adds --memory, --chunk, --nproc and --dist-timeout. With --nproc N > 1 the program starts N
// ranks of itself (ranks.hpp) instead of running the work.
void add_scale_options(cli::Program& prog, ScaleOptions& opts);

}  // namespace dnf::nn
