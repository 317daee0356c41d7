// sample: shape features by DDIM from the shape prior, then motion features of any length by
// the motion prior's sliding-window out-painting (supplement sec. 1.3).
#include <cstdio>
#include <map>

#include "common/cli/program.hpp"
#include "common/diffusion/ddim.hpp"
#include "common/diffusion/features.hpp"
#include "common/diffusion/prior.hpp"
#include "common/diffusion/train.hpp"
#include "common/formats/generated_file.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/random.hpp"
#include "common/nn/device.hpp"
#include "common/nn/field.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::diffusion {

// Item i's shape noise and motion noise come from their own streams (common/io/random.hpp),
// independent of the batch and the count.
using formats::layout_text;

SampleReport sample(const SampleJob& job) {
  io::check_output_path(job.output, job.force);
  if (job.frames < 1) throw UsageError("--frames must be >= 1");
  if (job.steps < 1) throw UsageError("--steps must be >= 1");
  c10::InferenceMode inference;  // no autograd bookkeeping anywhere in sampling
  if (job.batch < 1) throw UsageError("--batch must be >= 1");
  if (job.context_mode != "auto" && job.context_mode != "renoise" && job.context_mode != "clean")
    throw UsageError("--context-mode must be auto, renoise or clean, not '" + job.context_mode + "'");
  if (job.shapes.empty() && job.count < 1) throw UsageError("--count must be >= 1");
  if (job.shape_prior.empty() && job.shapes.empty()) throw UsageError("give --shape-prior (or --shapes FILE)");
  nn::configure_threads(job.threads);
  const torch::Device device = nn::select_device(job.device);
  MotionPrior mp = read_motion_prior(job.motion_prior);
  const int64_t W = mp.config.window;
  if (job.frames > W && (job.context < 0 || job.context >= W))
    throw UsageError("--context must be in [0, " + std::to_string(W) + ") for the motion prior's window of " +
                     std::to_string(W));

  // Shape features: sampled, or given.
  TokenLayout shape_layout;
  std::vector<std::string> names;
  torch::Tensor shape_features;  // (N, Ds)
  const double t0 = cli::now_seconds();
  if (!job.shapes.empty()) {
    FeatureSet given = read_shape_features(job.shapes);
    shape_layout = given.layout;
    names = job.names.empty() ? given.names : job.names;
    shape_features = select_by_name(given, names);
  } else {
    ShapePrior sp = read_shape_prior(job.shape_prior);
    shape_layout = sp.config.layout;
    const Schedule sch = sp.diffusion.schedule();
    const auto steps = sch.strided(job.steps);
    sp.net->to(device);
    sp.net->eval();
    sp.net->set_compute_type(nn::compute_type_for(job.precision, device));
    nn::use_threads_for(sp.net->compute, device);
    const Standardizer st = sp.stats.to(device);
    const int64_t D = layout_size(shape_layout);
    std::vector<torch::Tensor> parts;
    for (int64_t lo = 0; lo < job.count; lo += job.batch) {
      const int64_t n = std::min(job.batch, job.count - lo);
      std::vector<torch::Generator> gens;
      for (int64_t i = lo; i < lo + n; ++i) gens.push_back(make_generator(derive_seed(job.seed, streams::kShapeNoise, i)));
      Denoiser net = [&](const torch::Tensor& x, int64_t t) {
        return sp.net->forward(x, torch::full({x.size(0)}, t, torch::kLong).to(device));
      };
      auto z = ddim_sample(sch, net, per_item_noise(gens, {D}).to(device), steps, job.eta, gens);
      parts.push_back(st.invert(z).to(torch::kCPU));
    }
    shape_features = torch::cat(parts, 0);
    char buf[32];
    for (int64_t i = 0; i < job.count; ++i) {
      std::snprintf(buf, sizeof buf, "sample_%04lld", static_cast<long long>(i));
      names.push_back(buf);
    }
  }
  if (!same_layout(shape_layout, mp.config.shape_layout))
    throw InputError("shape token layout " + layout_text(shape_layout) + " is not the one the motion prior was trained on (" +
                         layout_text(mp.config.shape_layout) + ")",
                     job.shapes.empty() ? job.shape_prior : job.shapes);
  const int64_t N = shape_features.size(0);

  // Motion features: windows of W frames, extended by out-painting.
  const Schedule sch = mp.diffusion.schedule();
  const auto steps = sch.strided(job.steps);
  mp.net->to(device);
  mp.net->eval();
  mp.net->set_compute_type(nn::compute_type_for(job.precision, device));
  nn::use_threads_for(mp.net->compute, device);
  ContextMode mode = mp.config.clean_context ? ContextMode::clean : ContextMode::renoise;
  if (job.context_mode == "renoise") mode = ContextMode::renoise;
  else if (job.context_mode == "clean") {
    if (!mp.config.clean_context)
      throw UsageError("--context-mode clean needs a motion prior trained with clean-context windows (" + job.motion_prior + ")",
                       "train it with --context-training > 0, or use --context-mode renoise or auto");
    mode = ContextMode::clean;
  }
  const Standardizer st = mp.stats.to(device), cst = mp.condition_stats.to(device);
  const int64_t Dm = layout_size(mp.config.layout);
  std::vector<torch::Tensor> parts;
  for (int64_t lo = 0; lo < N; lo += job.batch) {
    const int64_t n = std::min(job.batch, N - lo);
    torch::NoGradGuard no_grad;
    const torch::Tensor cond = cst.apply(shape_features.narrow(0, lo, n).narrow(1, 0, mp.config.condition_dim()).to(device));
    std::vector<torch::Generator> gens;
    for (int64_t i = lo; i < lo + n; ++i) gens.push_back(make_generator(derive_seed(job.seed, streams::kMotionNoise, i)));
    WindowDenoiser net = [&](const torch::Tensor& x, int64_t t, int64_t clean) {
      torch::Tensor tt = torch::full({x.size(0)}, t, torch::kLong);
      if (clean > 0) {
        tt = tt.view({-1, 1}).repeat({1, x.size(1)});
        tt.narrow(1, 0, clean).zero_();
      }
      return mp.net->forward(x.to(device), tt.to(device), cond).to(torch::kCPU);
    };
    // Noise is drawn on the CPU (same numbers on every device); the windows live on the CPU.
    auto z = outpaint_sample(sch, net, W, Dm, job.frames, job.context, steps, gens, mode, nullptr, job.eta);
    parts.push_back(st.invert(z.to(device)).to(torch::kCPU));
  }
  torch::Tensor motion_features = torch::cat(parts, 0).contiguous();  // (N, T, Dm)
  shape_features = shape_features.contiguous();

  formats::GeneratedFile g;
  g.shape_features = nn::to_array(shape_features);
  g.motion_features = nn::to_array(motion_features);
  g.names = names;
  g.shape_layout = shape_layout;
  g.motion_layout = mp.config.layout;
  g.frames = job.frames;
  g.steps = int64_t(steps.size());
  g.context = job.context;
  g.context_mode = context_mode_name(mode);
  g.window = W;
  g.shapes_given = !job.shapes.empty();
  h5::Writer w(job.output, cli::provenance(job.config, job.seed, job.command), job.force);
  formats::write_generated_file(w, g);
  w.commit();
  SampleReport rep;
  rep.count = N;
  rep.frames = job.frames;
  rep.passes = job.frames <= W ? 1 : 1 + (job.frames - W + (W - job.context) - 1) / (W - job.context);
  rep.context_mode = context_mode_name(mode);
  rep.seconds = cli::now_seconds() - t0;
  return rep;
}

}  // namespace dnf::diffusion
