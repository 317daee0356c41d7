// FitSettings from a preset section (see fit.hpp).
#include <cmath>

#include "common/formats/field_config.hpp"
#include "common/io/error.hpp"
#include "common/nn/fit.hpp"

namespace dnf::nn {

cli::KeyTable field_keys(const std::string& kind) {
  const bool motion = kind == "motion";
  cli::KeyTable k = {
      cli::integer_key("code_dim", 1, formats::kMaxCodeDim, motion ? "Motion code size Lm (per frame)" : "Shape code size Ls"),
      cli::integer_key("width", 1, formats::kMaxFieldWidth, "Hidden layer width"),
      cli::integer_key("depth", 1, formats::kMaxFieldDepth, "Hidden layers (depth + 1 linear layers)"),
      cli::integer_key("skip_layer", 0, formats::kMaxFieldDepth, "Layer whose input is [h, codes, encoding] (0 = no skip)"),
      cli::integer_key("frequencies", 0, formats::kMaxFrequencies, "Positional-encoding frequencies F (3 + 6F values)"),
      cli::integer_key("epochs", 1, cli::kMaxEpochs, "Training epochs"),
      cli::integer_key("batch_sequences", 1, 1e6, motion ? "Sequences per step (all their frames)" : "Sequences per step"),
      cli::integer_key("points_per_sequence", 1, 1e8,
                       motion ? "Correspondence points per sequence per step (the same in every frame)"
                              : "SDF samples per sequence per step"),
      cli::real_key("lr_decoder", 0, 1, "Adam learning rate of the network"),
      cli::real_key("lr_codes", 0, 1, "Adam learning rate of the codes"),
      cli::integer_key("lr_interval", 1, cli::kMaxEpochs, "Epochs between learning-rate reductions"),
      cli::real_key("lr_factor", 0, 1, "Learning-rate reduction factor"),
      cli::real_key("code_reg", 0, 1000, "Code regularisation weight"),
      cli::integer_key("code_reg_ramp", 0, cli::kMaxEpochs, "Epochs over which the code regularisation ramps in"),
      cli::text_key("precision", {"fp32", "bf16", "auto"},
                    "Hidden-layer products: fp32, bf16 or auto (bf16 where the CPU or GPU has native bf16)")};
  if (motion) k.push_back(cli::text_key("loss", {"l1", "mse"}, "Position loss"));
  else k.push_back(cli::real_key("clamp", 1e-6, 10, "SDF clamp of the L1 loss"));
  return k;
}

FitSettings FitSettings::from_json(const nlohmann::json& s, const std::string& where) {
  FitSettings f;
  try {
    f.code_dim = s.at("code_dim");
    f.width = s.at("width");
    f.depth = s.at("depth");
    f.skip_layer = s.at("skip_layer");
    f.frequencies = s.at("frequencies");
    f.epochs = s.at("epochs");
    f.batch_sequences = s.at("batch_sequences");
    f.points_per_sequence = s.at("points_per_sequence");
    f.lr_decoder = s.at("lr_decoder");
    f.lr_codes = s.at("lr_codes");
    f.lr_interval = s.at("lr_interval");
    f.lr_factor = s.at("lr_factor");
    f.code_reg = s.at("code_reg");
    f.code_reg_ramp = s.at("code_reg_ramp");
    f.precision = s.at("precision");
    if (s.contains("clamp")) f.clamp = s["clamp"];
    if (s.contains("loss")) f.loss = s["loss"];
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("preset section is incomplete or mistyped: ") + e.what(), where);
  }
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
