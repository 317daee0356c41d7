// svd-compress's preset keys (torch-free; see compress.hpp).
#include "common/dictionary/compress.hpp"

#include "common/formats/field_config.hpp"

namespace dnf::dictionary {

cli::KeyTable compress_keys() {
  cli::KeyTable k = {
      cli::integer_key("k", 1, formats::kMaxFieldWidth, "SVD components kept per layer (k_l = min(k, out, in))"),
      cli::integer_key("r", 0, formats::kMaxFieldWidth, "Rank of the shared residual"),
      cli::integer_key("epochs", 0, cli::kMaxEpochs, "Fine-tuning epochs"),
      cli::real_key("lr", 1e-12, 10, "Adam learning rate"),
      cli::integer_key("lr_interval", 1, cli::kMaxEpochs, "Epochs between learning-rate reductions"),
      cli::real_key("lr_factor", 1e-6, 1, "Learning-rate reduction factor"),
      cli::real_key("residual_init_std", 0, 10, "Standard deviation of the residual factors' initialisation (0: zero residual)"),
      cli::integer_key("batch_instances", 1, 1e6, "Instances per step (shape: sequences; motion: sequence-frames)"),
      cli::integer_key("points_per_instance", 1, 1e8, "Samples per instance per step"),
      cli::real_key("clamp", 1e-6, 10, "Shape: SDF clamp of the L1 loss (the loss is divided by it)"),
      cli::text_key("loss", {"l1", "mse"}, "Motion: position loss"),
      cli::real_key("svd_reg", 0, 1e6,
                    "Weight of the orthogonality penalty keeping the residual out of the kept SVD subspace (0: off, as "
                    "the released run)"),
      cli::text_key("precision", {"fp32", "bf16", "auto"},
                    "Fine-tuning products of the hidden layers: fp32, bf16 or auto (bf16 where the CPU or GPU has "
                    "native bf16); the reconstruction errors are measured in fp32")};
  k[9].only_section = "shape_dict";
  k[10].only_section = "motion_dict";
  return k;
}

}  // namespace dnf::dictionary
