// Resumable training for every libtorch trainer (fit-shape, fit-motion, svd-compress,
// train-shape, train-motion): checkpoints of modules, optimisers, free tensors, counters,
// loss history and our RNG; --checkpoint-every / --resume / --checkpoint; SIGINT/SIGTERM
// write a checkpoint and exit 4; NaN or exploding loss stops with exit 1 and leaves the last
// good checkpoint untouched.
//
// Typical use (see stages/fit-shape for a complete one):
//   nn::CheckpointOptions copts;  nn::add_checkpoint_options(prog, copts);       // before run()
//   ...
//   nn::Checkpoint ckpt(nn::checkpoint_path(copts, output));
//   ckpt.add("net", *net);  ckpt.add("opt", optimizer);  ckpt.add("codes", codes);
//   nn::TrainingLoop loop(ckpt, copts, fingerprint, seed);
//   loop.start();                                  // loads when --resume, else seeds state().rng
//   for (; loop.state().epoch < epochs; loop.end_epoch()) {
//     auto order = nn::epoch_rng(seed, loop.state().epoch) ...;   // per-epoch batch order
//     for (int64_t b = loop.state().epoch_step; b < batches; ++b) {  // resumes mid-epoch
//       ... draw with loop.state().rng; loss = ...; backward; step ...
//       loop.end_step(loss);                       // may throw Failure / Interrupted
//     }
//   }
//   ... write the output ...;  loop.finish();      // removes the checkpoint file
//
// Resuming gives bit-identical results to an uninterrupted run on the CPU with the same
// threads, provided all randomness after start() comes from state().rng or epoch_rng().
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "common/cli/program.hpp"
#include "common/io/random.hpp"
#include "common/nn/options.hpp"
#include "common/nn/training_state.hpp"

namespace dnf::nn {

// CheckpointOptions, add_checkpoint_options() and checkpoint_path() are in options.hpp.

// TrainingState and its checkpoint record are in training_state.hpp.

// A deterministic generator for epoch-level choices (batch order), independent of how many
// numbers the steps drew, so an epoch can be resumed in the middle.
Rng epoch_rng(uint64_t seed, int64_t epoch);

// The set of things saved together. Objects are held by reference: they must outlive this.
class Checkpoint {
 public:
  explicit Checkpoint(std::string path);
  void add(const std::string& name, torch::nn::Module& module);
  void add(const std::string& name, torch::optim::Optimizer& optimizer);
  void add(const std::string& name, torch::Tensor& tensor);  // a free tensor (loaded in place)

  const std::string& path() const { return path_; }
  bool exists() const;
  // Atomic: written to a temporary name and renamed. `fingerprint` is whatever must match on
  // resume (network sizes, inputs...); it is stored and compared by load().
  void save(const TrainingState& state, const nlohmann::json& fingerprint) const;
  // InputError when the file is missing, unreadable, lacks an object or has another fingerprint.
  void load(TrainingState& state, const nlohmann::json& fingerprint);
  void remove() const;

 private:
  std::string path_;
  std::vector<std::pair<std::string, torch::nn::Module*>> modules_;
  std::vector<std::pair<std::string, torch::optim::Optimizer*>> optimizers_;
  std::vector<std::pair<std::string, torch::Tensor*>> tensors_;
};

class TrainingLoop {
 public:
  TrainingLoop(Checkpoint& checkpoint, CheckpointOptions opts, nlohmann::json fingerprint, uint64_t seed);

  // Installs the SIGINT/SIGTERM handler. With --resume loads the checkpoint (InputError when
  // there is none) and returns true; otherwise seeds state().rng from the seed and returns false.
  bool start();
  TrainingState& state() { return state_; }
  const TrainingState& state() const { return state_; }

  // After each optimiser step with that step's loss. Throws Failure when the loss is not finite
  // or exploded (the checkpoint on disk, if any, is the last good one and is kept); on SIGINT
  // or SIGTERM writes a checkpoint and throws Interrupted (exit 4). Data-parallel trainers pass
  // the loss summed over the ranks and whether any rank was interrupted, so all ranks agree.
  void end_step(double loss) { end_step(loss, cli::interrupted()); }
  void end_step(double loss, bool interrupted);
  // Only the writing rank (rank 0) writes and removes checkpoints; the others keep the state.
  void set_writer(bool writer) { writer_ = writer; }
  // After each epoch: records the epoch's mean loss, advances the epoch, writes the periodic
  // checkpoint (--checkpoint-every) and handles an interrupt like end_step.
  void end_epoch();
  // Writes a checkpoint now.
  void save() const;
  // Training is complete and its output written: removes the checkpoint file.
  void finish();

 private:
  [[noreturn]] void interrupt();
  Checkpoint& ckpt_;
  CheckpointOptions opts_;
  nlohmann::json fingerprint_;
  uint64_t seed_;
  TrainingState state_;
  bool saved_once_ = false;
  bool writer_ = true;
  bool stop_ = false;  // an interrupt seen at the last end_step
};

}  // namespace dnf::nn
