// Checkpoint meta records (see training_state.hpp).
#include "common/nn/training_state.hpp"

#include <cmath>

#include "common/io/error.hpp"

namespace dnf::nn {

nlohmann::json training_meta(const TrainingState& s, const nlohmann::json& fingerprint) {
  return {{"format", kCheckpointFormat}, {"version", 1},
          {"fingerprint", fingerprint},  {"epoch", s.epoch},
          {"step", s.step},              {"epoch_step", s.epoch_step},
          {"epoch_loss_sum", s.epoch_loss_sum}, {"loss_history", s.loss_history},
          {"rng", s.rng.state()},        {"extra", s.extra}};
}

TrainingState training_state_from_meta(const nlohmann::json& meta, const std::string& where) {
  if (!meta.is_object() || !meta.contains("format") || meta["format"] != kCheckpointFormat)
    throw InputError("not a dnf4d checkpoint", where);
  TrainingState s;
  try {
    const auto counter = [&](const char* key) {
      const nlohmann::json& v = meta.at(key);
      if (!v.is_number_integer() || v.get<int64_t>() < 0) throw std::invalid_argument(key);
      return v.get<int64_t>();
    };
    s.epoch = counter("epoch");
    s.step = counter("step");
    s.epoch_step = counter("epoch_step");
    if (!meta.at("epoch_loss_sum").is_number()) throw std::invalid_argument("epoch_loss_sum");
    s.epoch_loss_sum = meta["epoch_loss_sum"].get<double>();
    const nlohmann::json& history = meta.at("loss_history");
    if (!history.is_array() || static_cast<int64_t>(history.size()) > s.epoch) throw std::invalid_argument("loss_history");
    for (const auto& l : history) {
      if (!l.is_number()) throw std::invalid_argument("loss_history");
      s.loss_history.push_back(l.get<double>());
    }
    const nlohmann::json& rng = meta.at("rng");
    if (!rng.is_array() || rng.size() != 4) throw std::invalid_argument("rng");
    Rng::State st{};
    for (size_t i = 0; i < 4; ++i) {
      if (!rng[i].is_number_unsigned()) throw std::invalid_argument("rng");
      st[i] = rng[i].get<uint64_t>();
    }
    s.rng.set_state(st);
    if (!meta.at("extra").is_object()) throw std::invalid_argument("extra");
    s.extra = meta["extra"];
  } catch (const std::exception& e) {
    throw InputError(std::string("checkpoint record is incomplete or mistyped (") + e.what() + ")", where);
  }
  return s;
}

}  // namespace dnf::nn
