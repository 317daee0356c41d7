// Shape and motion diffusion transformers.
#include "common/diffusion/transformer.hpp"

#include <cmath>

#include <ATen/autocast_mode.h>

namespace dnf::diffusion {

namespace F = torch::nn::functional;

namespace {
// Autocast to `type` on `device` for the scope (nothing for float32); `off` switches an
// enclosing autocast off instead (the output heads stay in float32). Restores the state it found.
class AutocastScope {
 public:
  AutocastScope(torch::ScalarType type, const torch::Device& device, bool off = false)
      : active_(off || type == torch::kBFloat16), cuda_(device.is_cuda()) {
    if (!active_) return;
    was_ = cuda_ ? at::autocast::is_enabled() : at::autocast::is_cpu_enabled();
    dtype_ = cuda_ ? at::autocast::get_autocast_gpu_dtype() : at::autocast::get_autocast_cpu_dtype();
    if (!off) {
      if (cuda_) at::autocast::set_autocast_gpu_dtype(type);
      else at::autocast::set_autocast_cpu_dtype(type);
      at::autocast::increment_nesting();
    }
    set(!off);
  }
  ~AutocastScope() {
    if (!active_) return;
    set(was_);
    if (cuda_) at::autocast::set_autocast_gpu_dtype(dtype_);
    else at::autocast::set_autocast_cpu_dtype(dtype_);
    if (nested_ && at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  }
  AutocastScope(const AutocastScope&) = delete;
  AutocastScope& operator=(const AutocastScope&) = delete;

 private:
  void set(bool on) {
    if (cuda_) at::autocast::set_enabled(on);
    else at::autocast::set_cpu_enabled(on);
    if (on && !nested_) nested_ = true;
  }
  bool active_, cuda_, was_ = false, nested_ = false;
  torch::ScalarType dtype_ = torch::kFloat32;
};

// The output heads in float32 whatever the scope's autocast.
torch::Tensor float_heads(PieceHeads& heads, const torch::Tensor& tokens) {
  AutocastScope off(torch::kFloat32, tokens.device(), /*off=*/true);
  return heads(tokens.to(torch::kFloat32));
}
}  // namespace

torch::Tensor timestep_token(const torch::Tensor& t) {
  // In double: w_i t reaches 2^20 * 500, where float would lose the phase entirely.
  auto td = t.to(torch::kDouble).reshape({-1, 1});
  auto w = torch::pow(2.0, torch::linspace(0.0, 20.0, kTimeFrequencies, torch::kDouble)).to(t.device()).reshape({1, -1});
  auto arg = td * w;
  return torch::cat({torch::sin(arg), torch::cos(arg), td}, 1).to(torch::kFloat);
}

AttentionImpl::AttentionImpl(int64_t width, int64_t heads_, int64_t kv_dim) : heads(heads_) {
  q = register_module("q", torch::nn::Linear(width, width));
  k = register_module("k", torch::nn::Linear(kv_dim, width));
  v = register_module("v", torch::nn::Linear(kv_dim, width));
  out = register_module("out", torch::nn::Linear(width, width));
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& ctx) {
  const int64_t b = x.size(0), n = x.size(1), m = ctx.size(1), w = x.size(2), dh = w / heads;
  // One key (the reference's latent condition): softmax over it is exactly 1, so every query
  // gets its value; q and k do not change the result (nor get a gradient, as in the full form).
  if (m == 1) return out(v(ctx)).expand({b, n, w});
  // The projections that share an input as one product (weights concatenated per call: the
  // parameters stay q, k and v), about 10% fewer operations in a small transformer's step.
  torch::Tensor qh, kh, vh;
  if (x.is_same(ctx)) {
    auto qkv = F::linear(x, torch::cat({q->weight, k->weight, v->weight}), torch::cat({q->bias, k->bias, v->bias}))
                   .view({b, n, 3, heads, dh})
                   .permute({2, 0, 3, 1, 4});  // (3, B, H, N, dh)
    qh = qkv[0], kh = qkv[1], vh = qkv[2];
  } else {
    qh = q(x).view({b, n, heads, dh}).transpose(1, 2);  // (B, H, N, dh)
    auto kv = F::linear(ctx, torch::cat({k->weight, v->weight}), torch::cat({k->bias, v->bias}))
                  .view({b, m, 2, heads, dh})
                  .permute({2, 0, 3, 1, 4});  // (2, B, H, M, dh)
    kh = kv[0], vh = kv[1];
  }
  // The products in the scope's precision (under autocast: bf16, accumulated in float32); the
  // softmax in float32.
  auto att = torch::softmax(torch::matmul(qh, kh.transpose(-2, -1)).to(torch::kFloat) / std::sqrt(double(dh)), -1);
  return out(torch::matmul(att, vh).transpose(1, 2).reshape({b, n, w}));
}

MlpImpl::MlpImpl(int64_t width) {
  fc1 = register_module("fc1", torch::nn::Linear(width, 4 * width));
  fc2 = register_module("fc2", torch::nn::Linear(4 * width, width));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) { return fc2(F::gelu(fc1(x))); }

static torch::nn::LayerNorm layer_norm(int64_t w) { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({w})); }

// The reference's initialisation: every linear weight N(0, 0.02^2), biases zero (LayerNorms 1
// and 0; the positional embeddings are drawn N(0, 0.02^2) where they are made).
void reference_init(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  for (auto& sub : m.modules(/*include_self=*/false))
    if (auto* lin = sub->as<torch::nn::Linear>()) {
      lin->weight.normal_(0.0, 0.02);
      if (lin->bias.defined()) lin->bias.zero_();
    }
}

ShapeBlockImpl::ShapeBlockImpl(int64_t width, int64_t heads) {
  norm1 = register_module("norm1", layer_norm(width));
  attn = register_module("attn", Attention(width, heads, width));
  norm2 = register_module("norm2", layer_norm(width));
  mlp = register_module("mlp", Mlp(width));
}

torch::Tensor ShapeBlockImpl::forward(torch::Tensor x) {
  auto h = norm1(x);
  x = x + attn(h, h);
  return x + mlp(norm2(x));
}

PieceProjectionImpl::PieceProjectionImpl(const TokenLayout& l, int64_t width) : layout(l) {
  for (const auto& p : layout) proj->push_back(torch::nn::Linear(torch::nn::LinearOptions(p.length, width).bias(false)));
  register_module("proj", proj);
}

torch::Tensor PieceProjectionImpl::forward(const torch::Tensor& f) {
  std::vector<torch::Tensor> tokens;
  int64_t at = 0;
  for (size_t i = 0; i < layout.size(); ++i) {
    tokens.push_back(proj[i]->as<torch::nn::Linear>()->forward(f.narrow(-1, at, layout[i].length).contiguous()));
    at += layout[i].length;
  }
  return torch::stack(tokens, -2);
}

PieceHeadsImpl::PieceHeadsImpl(const TokenLayout& layout, int64_t width) {
  for (const auto& p : layout) head->push_back(torch::nn::Linear(width, p.length));
  register_module("head", head);
}

torch::Tensor PieceHeadsImpl::forward(const torch::Tensor& tokens) {
  std::vector<torch::Tensor> parts;
  for (size_t i = 0; i < head->size(); ++i)
    parts.push_back(head[i]->as<torch::nn::Linear>()->forward(tokens.select(-2, int64_t(i))));
  return torch::cat(parts, -1);
}

ShapeTransformerImpl::ShapeTransformerImpl(const ShapeModelConfig& c) : config(c) {
  const int64_t w = c.width, n = int64_t(c.layout.size()) + 1;
  pieces = register_module("pieces", PieceProjection(c.layout, w));
  time = register_module("time", torch::nn::Linear(torch::nn::LinearOptions(kTimeTokenSize, w).bias(false)));
  norm_in = register_module("norm_in", layer_norm(w));
  position = register_parameter("position", torch::randn({n, w}) * 0.02);
  for (int64_t i = 0; i < c.blocks; ++i) blocks->push_back(ShapeBlock(w, c.heads));
  register_module("blocks", blocks);
  norm_out = register_module("norm_out", layer_norm(w));
  heads = register_module("heads", PieceHeads(c.layout, w));
}

torch::Tensor ShapeTransformerImpl::forward(const torch::Tensor& x_t, const torch::Tensor& t) {
  AutocastScope scope(compute, position.device());
  auto tok = torch::cat({pieces(x_t), time(timestep_token(t)).unsqueeze(1)}, 1);  // (B, P+1, w)
  auto x = norm_in(tok.to(torch::kFloat)) + position;  // the residual stream is float32
  for (const auto& b : *blocks) x = b->as<ShapeBlock>()->forward(x);
  x = norm_out(x);
  return float_heads(heads, x.narrow(1, 0, int64_t(config.layout.size())));
}

MotionBlockImpl::MotionBlockImpl(int64_t width, int64_t heads, int64_t kv_dim) {
  norm_spatial = register_module("norm_spatial", layer_norm(width));
  spatial = register_module("spatial", Attention(width, heads, width));
  norm_cross = register_module("norm_cross", layer_norm(width));
  cross = register_module("cross", Attention(width, heads, kv_dim));
  norm_temporal = register_module("norm_temporal", layer_norm(width));
  temporal = register_module("temporal", Attention(width, heads, width));
  norm_mlp = register_module("norm_mlp", layer_norm(width));
  mlp = register_module("mlp", Mlp(width));
}

torch::Tensor MotionBlockImpl::forward(torch::Tensor x, const torch::Tensor& cond) {
  const int64_t b = x.size(0), wf = x.size(1), n = x.size(2), w = x.size(3);
  // Spatial: the N tokens of each frame.
  auto h = norm_spatial(x).reshape({b * wf, n, w});
  x = x + spatial(h, h).view({b, wf, n, w});
  // Cross: every token of the window attends to the condition.
  h = norm_cross(x).reshape({b, wf * n, w});
  x = x + cross(h, cond).view({b, wf, n, w});
  // Temporal: the W frames at each token position.
  h = norm_temporal(x).transpose(1, 2).reshape({b * n, wf, w});
  x = x + temporal(h, h).view({b, n, wf, w}).transpose(1, 2);
  return x + mlp(norm_mlp(x));
}

MotionTransformerImpl::MotionTransformerImpl(const MotionModelConfig& c) : config(c) {
  const int64_t w = c.width, n = int64_t(c.layout.size()) + 1;
  const bool tokens = c.condition == "tokens";
  pieces = register_module("pieces", PieceProjection(c.layout, w));
  time = register_module("time", torch::nn::Linear(torch::nn::LinearOptions(kTimeTokenSize, w).bias(false)));
  norm_in = register_module("norm_in", layer_norm(w));
  position = register_parameter("position", torch::randn({n, w}) * 0.02);
  // As the reference: a learned N(0, 1) per-frame embedding added to the noisy window in
  // feature space, so frames are told apart from the first step (the projections are shared).
  frame = register_parameter("frame", torch::randn({c.window, layout_size(c.layout)}));
  if (tokens) {
    condition_pieces = register_module("condition_pieces", PieceProjection(c.shape_layout, w));
    norm_condition = register_module("norm_condition", layer_norm(w));
    condition_position = register_parameter("condition_position", torch::randn({int64_t(c.shape_layout.size()), w}) * 0.02);
  }
  const int64_t kv = tokens ? w : c.condition_dim();
  for (int64_t i = 0; i < c.blocks; ++i) blocks->push_back(MotionBlock(w, c.heads, kv));
  register_module("blocks", blocks);
  norm_out = register_module("norm_out", layer_norm(w));
  heads = register_module("heads", PieceHeads(c.layout, w));
}

torch::Tensor MotionTransformerImpl::forward(const torch::Tensor& x_t, const torch::Tensor& t,
                                             const torch::Tensor& condition) {
  AutocastScope scope(compute, position.device());
  const int64_t b = x_t.size(0), wf = x_t.size(1), w = config.width;
  // One step per window (B) or per frame (B, W): clean context frames are at step 0.
  auto tt = t.dim() == 2 ? time(timestep_token(t)).view({b, wf, 1, w})
                         : time(timestep_token(t)).view({b, 1, 1, w}).expand({b, wf, 1, w});
  auto tok = torch::cat({pieces(x_t + frame.narrow(0, 0, wf)), tt}, 2);  // (B, W, P+1, w)
  auto x = norm_in(tok.to(torch::kFloat)) + position;  // the residual stream is float32
  torch::Tensor cond;
  if (config.condition == "tokens") cond = norm_condition(condition_pieces(condition).to(torch::kFloat)) + condition_position;  // (B, Ps, w)
  else cond = condition.narrow(1, 0, config.condition_dim()).unsqueeze(1);  // (B, 1, Ls): the shape code
  for (const auto& blk : *blocks) x = blk->as<MotionBlock>()->forward(x, cond);
  x = norm_out(x);
  return float_heads(heads, x.narrow(2, 0, int64_t(config.layout.size())));
}


}  // namespace dnf::diffusion
