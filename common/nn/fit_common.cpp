// The auto-decoder training driver shared by the shape and motion fits (see fit_common.hpp).
#include "common/nn/fit_common.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include "common/cli/program.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/checkpoint.hpp"
#include "common/nn/step.hpp"

namespace dnf::nn::detail {

torch::Tensor random_normal(const std::vector<int64_t>& shape, double std, uint64_t seed, uint64_t salt) {
  Rng rng(derive_seed(seed, streams::kCodes, salt));
  torch::Tensor t = torch::empty(shape, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (int64_t i = 0; i < t.numel(); ++i) p[i] = static_cast<float>(std * rng.normal());
  return t;
}

torch::Tensor draw_indices(int64_t n, int64_t p, Rng& rng) {
  torch::Tensor t = torch::empty({p}, torch::kInt64);
  int64_t* out = t.data_ptr<int64_t>();
  if (p > n) {
    for (int64_t i = 0; i < p; ++i) out[i] = static_cast<int64_t>(rng.below(static_cast<uint64_t>(n)));
    return t;
  }
  // Partial Fisher-Yates over a fresh 0..n-1 (no state carried between steps).
  std::vector<int64_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (int64_t i = 0; i < p; ++i) {
    const int64_t j = i + static_cast<int64_t>(rng.below(static_cast<uint64_t>(n - i)));
    std::swap(idx[i], idx[j]);
    out[i] = idx[i];
  }
  return t;
}


void check_unique_names(const std::vector<std::string>& names, const std::vector<std::string>& paths) {
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < names.size(); ++i) {
    auto [it, fresh] = seen.emplace(names[i], i);
    if (!fresh)
      throw InputError("sequence name '" + names[i] + "' appears twice (also in " + paths[it->second] + ")", paths[i],
                       "every input must be a different sequence");
  }
}

double field_bytes_per_row(const FieldConfig& c, torch::ScalarType compute) {
  double values = 2.0 * c.input_dim();
  for (int64_t l = 0; l < c.num_layers(); ++l) values += 3.0 * c.layer_out(l) + c.layer_in(l);
  const double elem = compute == torch::kBFloat16 ? 3.0 : 4.0;  // bf16 copies next to float32 gradients
  return values * elem;
}

FitReport train(const TrainSpec& spec, torch::Device device) {
  const FitJob& job = *spec.job;
  const FitSettings& s = job.settings;
  Field& f = *spec.field;
  const int64_t I = spec.instances;

  // Decoder and codes are separate Adam groups with their own learning rates (docs/stages.md, fit-shape).
  std::vector<torch::optim::OptimizerParamGroup> groups;
  if (!job.codes_only) {
    groups.emplace_back(f.net->parameters(), std::make_unique<torch::optim::AdamOptions>(s.lr_decoder));
  } else {
    for (auto& p : f.net->parameters()) p.requires_grad_(false);
  }
  f.codes.requires_grad_(true);
  groups.emplace_back(std::vector<torch::Tensor>{f.codes}, std::make_unique<torch::optim::AdamOptions>(s.lr_codes));
  torch::optim::Adam adam(std::move(groups), torch::optim::AdamOptions(s.lr_decoder));

  Checkpoint ckpt(checkpoint_path(job.checkpoint, job.output));
  ckpt.add("net", *f.net);
  ckpt.add("optimizer", adam);
  ckpt.add("codes", f.codes);
  nlohmann::json settings = job.config;
  const nlohmann::json fingerprint = {{"format", spec.format},  {"network", f.config.to_json()},
                                      {"names", f.names},       {"seed", job.seed},
                                      {"codes_only", job.codes_only}, {"batch", s.batch_sequences},
                                      {"points", s.points_per_sequence}};
  StepRunner runner(job.scale, device, "point evaluations");
  TrainingLoop loop(ckpt, job.checkpoint, fingerprint, job.seed);
  loop.set_writer(runner.is_root());
  loop.start();
  TrainingState& st = loop.state();

  const int64_t B = std::min<int64_t>(s.batch_sequences, I);
  const int64_t steps_per_epoch = (I + B - 1) / B;
  std::vector<torch::Tensor> dense;
  if (!job.codes_only) dense = f.net->parameters();
  int64_t params = 0;
  for (const auto& p : f.net->parameters()) params += p.numel();
  const double fixed_bytes = 16.0 * double(params + f.codes.numel());
  const double row_bytes = field_bytes_per_row(f.config, f.net->compute_type());
  cli::Progress progress("fit", s.epochs);
  const double t0 = cli::now_seconds();
  int64_t evals = 0;
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    const double scale = s.lr_scale(epoch);
    auto& pg = adam.param_groups();
    if (!job.codes_only) static_cast<torch::optim::AdamOptions&>(pg[0].options()).lr(s.lr_decoder * scale);
    static_cast<torch::optim::AdamOptions&>(pg.back().options()).lr(s.lr_codes * scale);
    Rng erng = epoch_rng(job.seed, epoch);
    const std::vector<int64_t> order = permutation(I, erng);
    for (int64_t b = st.epoch_step; b < steps_per_epoch; ++b) {
      const int64_t lo = b * B, n = std::min(B, I - lo);
      torch::Tensor seqs = torch::from_blob(const_cast<int64_t*>(order.data() + lo), {n}, torch::kInt64).clone();
      const FitBatch batch = spec.draw(seqs.to(device), st.rng);
      const auto& chunks = runner.plan(n, spec.frames, batch.x.size(1), row_bytes, fixed_bytes);
      adam.zero_grad();
      const double local = runner.backward(chunks, [&](const Chunk& c) { return spec.chunk_loss(batch, c, epoch); });
      const auto step = runner.reduce(local, dense, {{f.codes, batch.seqs}});
      adam.step();
      evals += n * spec.frames * batch.x.size(1);
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(step.loss, step.interrupted);
    }
    const double el = cli::now_seconds() - t0;
    char status[128];
    const double mean = st.epoch_step > 0 ? st.epoch_loss_sum / st.epoch_step : 0.0;
    std::snprintf(status, sizeof status, "loss %.5f, %.3g points/s", mean, el > 0 ? evals / el : 0.0);
    progress.update(epoch + 1, status);
  }
  const double seconds = cli::now_seconds() - t0;
  progress.finish();

  f.codes = f.codes.detach();
  f.loss.assign(st.loss_history.begin(), st.loss_history.end());
  if (runner.is_root()) {
    h5::Writer w(job.output, cli::provenance(job.config, job.seed, job.command), job.force);
    write_field(w, f);
    w.commit();
  }
  loop.finish();
  if (runner.is_root()) cli::info(runner.peak_memory());
  FitReport rep;
  rep.epochs = st.epoch;
  rep.steps = st.step;
  rep.final_loss = st.loss_history.empty() ? 0.0 : st.loss_history.back();
  rep.seconds = seconds;
  rep.points_per_second = seconds > 0 ? evals / seconds : 0.0;
  return rep;
}

}  // namespace dnf::nn::detail
