// The two diffusion transformers of supplement sec. 1.2-1.3: the shape model (one token per feature piece +
// a timestep token) and the motion model (a window of frames; spatial, cross and temporal
// attention per block). Both predict x0 from (x_t, t[, condition]).
#pragma once
#include <torch/torch.h>

#include "common/diffusion/model_config.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::diffusion {

// Timestep tokens (B, 257): [sin(w_i t), cos(w_i t), t], w_i = 2^linspace(0, 20, 128); t: (B).
torch::Tensor timestep_token(const torch::Tensor& t);

// Multi-head attention; queries from x (B, N, width), keys/values from ctx (B, M, kv_dim).
struct AttentionImpl : torch::nn::Module {
  AttentionImpl(int64_t width, int64_t heads, int64_t kv_dim);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& ctx);
  int64_t heads;
  torch::nn::Linear q{nullptr}, k{nullptr}, v{nullptr}, out{nullptr};
};
TORCH_MODULE(Attention);

// Linear(w, 4w), GELU, Linear(4w, w).
struct MlpImpl : torch::nn::Module {
  explicit MlpImpl(int64_t width);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Mlp);

// Pre-LN block: x += SelfAttn(LN x); x += MLP(LN x).
struct ShapeBlockImpl : torch::nn::Module {
  ShapeBlockImpl(int64_t width, int64_t heads);
  torch::Tensor forward(torch::Tensor x);
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  Attention attn{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(ShapeBlock);

// Splits features (..., D) into tokens (..., P, width) with one bias-free projection per piece.
struct PieceProjectionImpl : torch::nn::Module {
  PieceProjectionImpl(const TokenLayout& layout, int64_t width);
  torch::Tensor forward(const torch::Tensor& features);
  TokenLayout layout;
  torch::nn::ModuleList proj;
};
TORCH_MODULE(PieceProjection);

// Per-token heads with bias back to each piece's size, concatenated: (..., P, width) -> (..., D).
struct PieceHeadsImpl : torch::nn::Module {
  PieceHeadsImpl(const TokenLayout& layout, int64_t width);
  torch::Tensor forward(const torch::Tensor& tokens);
  torch::nn::ModuleList head;
};
TORCH_MODULE(PieceHeads);

// The precision of a transformer's matrix products: kBFloat16 runs the forward pass under
// autocast (linear layers and attention products in bf16; LayerNorm, softmax, the residual
// stream, the output heads, weights and optimiser state in fp32); kFloat32 everything in fp32.
struct ShapeTransformerImpl : torch::nn::Module {
  explicit ShapeTransformerImpl(const ShapeModelConfig& c);
  // x_t: (B, D); t: (B) int64 -> x0: (B, D), float32
  torch::Tensor forward(const torch::Tensor& x_t, const torch::Tensor& t);
  void set_compute_type(torch::ScalarType t) { compute = t; }
  torch::ScalarType compute = torch::kFloat32;
  ShapeModelConfig config;
  PieceProjection pieces{nullptr};
  torch::nn::Linear time{nullptr};
  torch::nn::LayerNorm norm_in{nullptr}, norm_out{nullptr};
  torch::Tensor position;  // (P + 1, width)
  torch::nn::ModuleList blocks;
  PieceHeads heads{nullptr};
};
TORCH_MODULE(ShapeTransformer);

// x += spatial self-attn (tokens of a frame); x += cross-attn to the condition;
// x += temporal self-attn (frames at one token position); x += MLP. All pre-LN.
struct MotionBlockImpl : torch::nn::Module {
  MotionBlockImpl(int64_t width, int64_t heads, int64_t kv_dim);
  // x: (B, W, N, width); cond: (B, M, kv_dim)
  torch::Tensor forward(torch::Tensor x, const torch::Tensor& cond);
  torch::nn::LayerNorm norm_spatial{nullptr}, norm_cross{nullptr}, norm_temporal{nullptr}, norm_mlp{nullptr};
  Attention spatial{nullptr}, cross{nullptr}, temporal{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(MotionBlock);

struct MotionTransformerImpl : torch::nn::Module {
  explicit MotionTransformerImpl(const MotionModelConfig& c);
  // x_t: (B, W, Dm); t: (B) or per frame (B, W) int64; condition: (B, condition_dim()) -> x0: (B, W, Dm)
  torch::Tensor forward(const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& condition);
  void set_compute_type(torch::ScalarType t) { compute = t; }
  torch::ScalarType compute = torch::kFloat32;
  MotionModelConfig config;
  PieceProjection pieces{nullptr}, condition_pieces{nullptr};
  torch::nn::Linear time{nullptr};
  torch::nn::LayerNorm norm_in{nullptr}, norm_condition{nullptr}, norm_out{nullptr};
  torch::Tensor position;            // (P + 1, width)
  torch::Tensor frame;               // (W, Dm), added to the noisy window
  torch::Tensor condition_position;  // (Ps, width), tokens mode
  torch::nn::ModuleList blocks;
  PieceHeads heads{nullptr};
};
TORCH_MODULE(MotionTransformer);

// The reference's initialisation: every linear weight N(0, 0.02^2), biases zero (training's
// `init normal`; the modules start with libtorch's defaults, Kaiming-uniform weights).
void reference_init(torch::nn::Module& m);

using nn::parameter_count;

}  // namespace dnf::diffusion
