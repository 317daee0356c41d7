// FitSettings from a preset section (see fit.hpp).
#include <cmath>

#include "common/cli/preset.hpp"
#include "common/io/error.hpp"
#include "common/nn/fit.hpp"

namespace dnf::nn {

FitSettings FitSettings::from_json(const nlohmann::json& s, const std::string& where) {
  FitSettings f;
  auto get = [&](const char* key) { return cli::require(s, key, where); };
  try {
    f.code_dim = get("code_dim");
    f.width = get("width");
    f.depth = get("depth");
    f.skip_layer = get("skip_layer");
    f.frequencies = get("frequencies");
    f.epochs = get("epochs");
    f.batch_sequences = get("batch_sequences");
    f.points_per_sequence = get("points_per_sequence");
    f.lr_decoder = get("lr_decoder");
    f.lr_codes = get("lr_codes");
    f.lr_interval = get("lr_interval");
    f.lr_factor = get("lr_factor");
    f.code_reg = get("code_reg");
    f.code_reg_ramp = get("code_reg_ramp");
    if (s.contains("clamp")) f.clamp = s["clamp"];
    if (s.contains("loss")) f.loss = s["loss"];
    if (s.contains("precision")) f.precision = s["precision"];
  } catch (const nlohmann::json::type_error& e) {
    throw InputError(std::string("preset value of the wrong type: ") + e.what(), where);
  }
  auto positive = [&](int64_t v, const char* key) {
    if (v < 1) throw UsageError(std::string(key) + " must be at least 1 (got " + std::to_string(v) + ")");
  };
  positive(f.code_dim, "code_dim");
  positive(f.width, "width");
  positive(f.depth, "depth");
  positive(f.epochs, "epochs");
  positive(f.batch_sequences, "batch_sequences");
  positive(f.points_per_sequence, "points_per_sequence");
  positive(f.lr_interval, "lr_interval");
  if (!(f.lr_decoder >= 0) || !(f.lr_codes >= 0)) throw UsageError("learning rates must be >= 0");
  if (!(f.clamp > 0)) throw UsageError("clamp must be > 0");
  if (f.precision != "fp32" && f.precision != "bf16" && f.precision != "auto")
    throw UsageError("precision must be fp32, bf16 or auto (got " + f.precision + ")");
  if (f.loss != "l1" && f.loss != "mse") throw UsageError("loss must be l1 or mse (got " + f.loss + ")");
  return f;
}

double FitSettings::lr_scale(int64_t epoch) const {
  return std::pow(lr_factor, static_cast<double>(epoch / lr_interval));
}

double FitSettings::reg_weight(int64_t epoch) const {
  const double ramp = code_reg_ramp > 0 ? std::min(1.0, static_cast<double>(epoch) / code_reg_ramp) : 1.0;
  return code_reg * ramp;
}

}  // namespace dnf::nn
