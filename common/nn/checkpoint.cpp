// Checkpoints and the training-loop bookkeeping (see checkpoint.hpp).
#include "common/nn/checkpoint.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "common/io/atomic_file.hpp"
#include "common/io/checksum.hpp"
#include "common/io/error.hpp"

namespace dnf::nn {

namespace {
constexpr char kCheckpointMagic[9] = "DNFCKPT1";
}  // namespace

Rng epoch_rng(uint64_t seed, int64_t epoch) {
  return Rng(derive_seed(seed, streams::kEpoch, static_cast<uint64_t>(epoch)));
}

Checkpoint::Checkpoint(std::string path) : path_(std::move(path)) {}
void Checkpoint::add(const std::string& name, torch::nn::Module& m) { modules_.emplace_back(name, &m); }
void Checkpoint::add(const std::string& name, torch::optim::Optimizer& o) { optimizers_.emplace_back(name, &o); }
void Checkpoint::add(const std::string& name, torch::Tensor& t) { tensors_.emplace_back(name, &t); }
bool Checkpoint::exists() const { return access(path_.c_str(), F_OK) == 0; }
void Checkpoint::remove() const { std::remove(path_.c_str()); }

void Checkpoint::save(const TrainingState& s, const nlohmann::json& fingerprint) const {
  torch::serialize::OutputArchive archive;
  const nlohmann::json meta = training_meta(s, fingerprint);
  archive.write("meta", c10::IValue(meta.dump()));
  for (const auto& [name, m] : modules_) {
    torch::serialize::OutputArchive sub;
    m->save(sub);
    archive.write("module." + name, sub);
  }
  for (const auto& [name, o] : optimizers_) {
    torch::serialize::OutputArchive sub;
    o->save(sub);
    archive.write("optimizer." + name, sub);
  }
  for (const auto& [name, t] : tensors_) archive.write("tensor." + name, t->detach().cpu());
  std::ostringstream payload(std::ios::binary);
  try {
    archive.save_to(payload);
  } catch (const std::exception& e) {
    throw Failure("cannot serialise the checkpoint (" + path_ + ")");
  }
  // A checked container (magic, length, checksum) around the libtorch archive, so a truncated or
  // damaged checkpoint is refused before libtorch reads it.
  const std::vector<char> bytes = io::wrap_checked(kCheckpointMagic, payload.str());
  io::AtomicFile out(path_, true);
  out.commit_bytes(bytes);
}

void Checkpoint::load(TrainingState& s, const nlohmann::json& fingerprint) {
  if (!exists())
    throw InputError("no checkpoint to resume from", path_, "run without --resume, or name it with --checkpoint");
  const std::vector<char> bytes = io::read_all(path_);
  const std::string_view body = io::unwrap_checked(bytes, kCheckpointMagic, "dnf4d checkpoint", path_);
  torch::serialize::InputArchive archive;
  nlohmann::json meta;
  try {
    std::istringstream in(std::string(body), std::ios::binary);
    archive.load_from(in);
    c10::IValue v;
    if (!archive.try_read("meta", v) || !v.isString()) throw std::runtime_error("no meta record");
    meta = nlohmann::json::parse(v.toStringRef());
  } catch (const std::exception& e) {
    throw InputError("not a dnf4d checkpoint", path_);
  }
  const TrainingState decoded = training_state_from_meta(meta, path_);
  if (!meta.contains("fingerprint") || meta["fingerprint"] != fingerprint)
    throw InputError("checkpoint was written by a different configuration or inputs", path_,
                     "resume with the same inputs and settings, or delete the checkpoint");
  const std::string* current = nullptr;
  try {
    for (const auto& [name, m] : modules_) {
      current = &name;
      torch::serialize::InputArchive sub;
      archive.read("module." + name, sub);
      m->load(sub);
    }
    for (const auto& [name, o] : optimizers_) {
      current = &name;
      torch::serialize::InputArchive sub;
      archive.read("optimizer." + name, sub);
      o->load(sub);
    }
    for (const auto& [name, t] : tensors_) {
      current = &name;
      torch::Tensor loaded;
      archive.read("tensor." + name, loaded);
      if (!loaded.sizes().equals(t->sizes())) throw std::runtime_error("shape differs");
      torch::NoGradGuard no_grad;
      t->copy_(loaded.to(t->device(), t->scalar_type()));
    }
  } catch (const std::exception& e) {
    throw InputError("checkpoint does not match this training run (" + (current ? *current : std::string("?")) + ")",
                     path_);
  }
  s = decoded;
}

TrainingLoop::TrainingLoop(Checkpoint& checkpoint, CheckpointOptions opts, nlohmann::json fingerprint, uint64_t seed)
    : ckpt_(checkpoint), opts_(std::move(opts)), fingerprint_(std::move(fingerprint)), seed_(seed) {}

bool TrainingLoop::start() {
  // Programs install the handler when they start (Program::set_resumable); a signal that came
  // while the inputs were being read is honoured here, with a checkpoint of the starting state.
  cli::install_interrupt_handler();
  const bool resumed = opts_.resume;
  if (resumed) {
    ckpt_.load(state_, fingerprint_);
    saved_once_ = true;
    cli::info("resuming from " + ckpt_.path() + " at epoch " + std::to_string(state_.epoch) + ", step " +
              std::to_string(state_.step));
  } else {
    state_.rng = Rng(derive_seed(seed_, streams::kTraining));
  }
  if (cli::interrupted()) interrupt();
  return resumed;
}

void TrainingLoop::save() const {
  if (writer_) ckpt_.save(state_, fingerprint_);
}

void TrainingLoop::interrupt() {
  save();
  throw Interrupted("interrupted at epoch " + std::to_string(state_.epoch) + ", step " + std::to_string(state_.step) +
                        "; checkpoint written to " + ckpt_.path(),
                    "run the same command with --resume to continue");
}

void TrainingLoop::end_step(double loss, bool interrupted) {
  double best = std::numeric_limits<double>::infinity();
  for (double l : state_.loss_history) best = std::min(best, l);
  const bool exploded = std::isfinite(best) && best > 0 && loss > opts_.explode_factor * best;
  if (!std::isfinite(loss) || exploded) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", loss);
    std::string kept = saved_once_ && ckpt_.exists() ? "; the last good checkpoint is kept in " + ckpt_.path()
                                                     : "; no checkpoint was written (use --checkpoint-every)";
    throw Failure(std::string("training diverged: ") + (std::isfinite(loss) ? "exploding" : "non-finite") +
                      " loss " + buf + " at epoch " + std::to_string(state_.epoch) + ", step " +
                      std::to_string(state_.step) + kept,
                  "lower the learning rates (--lr-*) and resume, or check the inputs for bad values");
  }
  state_.step += 1;
  state_.epoch_step += 1;
  state_.epoch_loss_sum += loss;
  stop_ = interrupted;
  if (stop_) interrupt();
}

void TrainingLoop::end_epoch() {
  const double mean = state_.epoch_step > 0 ? state_.epoch_loss_sum / state_.epoch_step : 0.0;
  state_.loss_history.push_back(mean);
  state_.epoch += 1;
  state_.epoch_step = 0;
  state_.epoch_loss_sum = 0;
  if (stop_) interrupt();
  if (opts_.every > 0 && state_.epoch % opts_.every == 0) {
    save();
    saved_once_ = true;
  }
}

void TrainingLoop::finish() {
  if (writer_ && ckpt_.exists() && (saved_once_ || opts_.resume)) ckpt_.remove();
}

}  // namespace dnf::nn
