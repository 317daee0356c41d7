// What a trainer needs to continue exactly where it stopped, and its record in a checkpoint
// (torch-free, so the checkpoint fuzz target can decode records without libtorch).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/io/random.hpp"

namespace dnf::nn {

struct TrainingState {
  int64_t epoch = 0;                   // completed epochs
  int64_t step = 0;                    // optimiser steps taken in total
  int64_t epoch_step = 0;              // steps taken in the current, unfinished epoch
  double epoch_loss_sum = 0;           // sum of the step losses of the current epoch
  std::vector<double> loss_history;    // mean step loss of every completed epoch
  Rng rng;                             // all randomness of the training steps
  nlohmann::json extra = nlohmann::json::object();  // the trainer's own small state
};

inline constexpr const char* kCheckpointFormat = "dnf.checkpoint";

// The checkpoint's "meta" record: format, version, fingerprint and the state.
nlohmann::json training_meta(const TrainingState& s, const nlohmann::json& fingerprint);
// The state of a meta record; InputError naming `where` when the record is not a dnf.checkpoint
// one or a field is missing, mistyped or out of range (counters negative, loss_history longer
// than the epochs).
TrainingState training_state_from_meta(const nlohmann::json& meta, const std::string& where);

}  // namespace dnf::nn
