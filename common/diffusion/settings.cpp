// The preset keys of train-shape, train-motion and sample (torch-free; see train.hpp).
#include "common/diffusion/train.hpp"

namespace dnf::diffusion {

cli::KeyTable diffusion_keys(bool motion) {
  cli::KeyTable k = {
      cli::integer_key("width", 1, cli::kMaxWidth, "Transformer width (a multiple of heads)"),
      cli::integer_key("blocks", 0, 1024, "Transformer blocks"),
      cli::integer_key("heads", 1, 1024, "Attention heads"),
      cli::integer_key("timesteps", 1, 100000, "Diffusion steps T"),
      cli::real_key("beta_start", 1e-8, 0.999, "First beta of the linear schedule"),
      cli::real_key("beta_end", 1e-8, 0.999, "Last beta of the linear schedule (>= beta-start)"),
      cli::integer_key("epochs", 0, cli::kMaxEpochs, "Training epochs"),
      cli::integer_key("batch", 1, 1e6, motion ? "Windows per optimiser step" : "Examples per optimiser step"),
      cli::real_key("lr", 1e-12, 10, "AdamW learning rate"),
      cli::real_key("weight_decay", 0, 10, "AdamW weight decay"),
      cli::real_key("lr_decay", 1e-6, 1, "Learning-rate factor applied every lr-decay-every epochs"),
      cli::integer_key("lr_decay_every", 1, cli::kMaxEpochs, "Epochs between learning-rate decays"),
      cli::bool_key("standardize", "Standardise every feature dimension (statistics stored in the prior)"),
      cli::bool_key("decay_all", "Weight decay on every parameter, as the released run (AdamW(self.parameters())); "
                                 "false: on the linear weights only, not on biases, LayerNorms and embeddings"),
      cli::text_key("init", {"normal", "default"},
                    "Initial linear weights: normal = N(0, 0.02^2) with zero biases (the reference), default = "
                    "libtorch's Kaiming-uniform"),
      cli::text_key("precision", {"fp32", "bf16", "auto"},
                    "Matrix products of the transformer: fp32, bf16 (autocast; LayerNorm, softmax, heads, weights "
                    "and AdamW state in fp32) or auto (bf16 where the CPU or GPU has native bf16)")};
  if (motion) {
    k.push_back(cli::integer_key("window", 1, 1024, "Frames per training window W"));
    k.push_back(cli::text_key("condition", {"tokens", "latent"},
                              "Shape condition: tokens (cross-attend to the shape feature's tokens) or latent (the shape "
                              "code, as the reference)"));
    k.push_back(cli::bool_key("reverse", "Also train on every window in reversed frame order"));
    k.push_back(cli::integer_key("jitter_max_step", 0, 100000,
                                 "Condition jitter: noise the shape condition to a step drawn from [0, J] (0 = off)"));
    k.push_back(cli::real_key("context_training", 0, 1,
                              "Fraction of windows trained with their first 1..W-1 frames clean, so sample can continue a "
                              "clean context (0 = the reference)"));
  }
  return k;
}

cli::KeyTable sample_keys() {
  return {cli::integer_key("steps", 1, 100000, "DDIM steps (a strided subset of the prior's diffusion steps)"),
          cli::integer_key("context", 0, 1023, "Out-painting context frames c (each pass adds window - c frames)"),
          cli::frames_key(1, "Frames per generated sequence T"),
          cli::text_key("precision", {"fp32", "bf16", "auto"},
                        "Matrix products of the priors while sampling: fp32, bf16 or auto (bf16 where native)")};
}

}  // namespace dnf::diffusion
