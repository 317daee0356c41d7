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

namespace dnf::nn::detail {

torch::Tensor random_normal(const std::vector<int64_t>& shape, double std, uint64_t seed, uint64_t salt) {
  std::seed_seq seq{static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32), static_cast<uint32_t>(salt),
                    0x636f6465u};
  std::mt19937_64 rng(seq);
  std::normal_distribution<float> normal(0.0f, static_cast<float>(std));
  torch::Tensor t = torch::empty(shape, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (int64_t i = 0; i < t.numel(); ++i) p[i] = normal(rng);
  return t;
}

std::vector<int64_t> permutation(int64_t n, std::mt19937_64& rng) {
  std::vector<int64_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int64_t i = n - 1; i > 0; --i) std::swap(p[i], p[rng() % static_cast<uint64_t>(i + 1)]);
  return p;
}

torch::Tensor draw_indices(int64_t n, int64_t p, std::mt19937_64& rng) {
  torch::Tensor t = torch::empty({p}, torch::kInt64);
  int64_t* out = t.data_ptr<int64_t>();
  if (p > n) {
    for (int64_t i = 0; i < p; ++i) out[i] = static_cast<int64_t>(rng() % static_cast<uint64_t>(n));
    return t;
  }
  // Partial Fisher-Yates over a fresh 0..n-1 (no state carried between steps).
  std::vector<int64_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  for (int64_t i = 0; i < p; ++i) {
    const int64_t j = i + static_cast<int64_t>(rng() % static_cast<uint64_t>(n - i));
    std::swap(idx[i], idx[j]);
    out[i] = idx[i];
  }
  return t;
}

void check_finite(const std::vector<float>& v, const std::string& where) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw InputError("non-finite value at element " + std::to_string(i), where);
}

std::string sequence_name(const h5::Reader& r) {
  if (r.has_attr("", "name")) {
    const auto a = r.attr("", "name");
    if (a.is_string() && !a.get<std::string>().empty()) return a.get<std::string>();
  }
  std::string n = r.path();
  if (auto s = n.find_last_of('/'); s != std::string::npos) n = n.substr(s + 1);
  if (auto d = n.find('.'); d != std::string::npos && d > 0) n = n.substr(0, d);
  return n;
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

FitReport train(const TrainSpec& spec, torch::Device device) {
  const FitJob& job = *spec.job;
  const FitSettings& s = job.settings;
  Field& f = *spec.field;
  const int64_t I = spec.instances;

  // Decoder and codes are separate Adam groups with their own learning rates (SPEC 2).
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
  TrainingLoop loop(ckpt, job.checkpoint, fingerprint, job.seed);
  loop.start();
  TrainingState& st = loop.state();

  const int64_t B = std::min<int64_t>(s.batch_sequences, I);
  const int64_t steps_per_epoch = (I + B - 1) / B;
  cli::Progress progress("fit", s.epochs);
  const double t0 = cli::now_seconds();
  int64_t evals = 0;
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    const double scale = s.lr_scale(epoch);
    auto& pg = adam.param_groups();
    if (!job.codes_only) static_cast<torch::optim::AdamOptions&>(pg[0].options()).lr(s.lr_decoder * scale);
    static_cast<torch::optim::AdamOptions&>(pg.back().options()).lr(s.lr_codes * scale);
    std::mt19937_64 erng = epoch_rng(job.seed, epoch);
    const std::vector<int64_t> order = permutation(I, erng);
    for (int64_t b = st.epoch_step; b < steps_per_epoch; ++b) {
      const int64_t lo = b * B, n = std::min(B, I - lo);
      torch::Tensor seqs = torch::from_blob(const_cast<int64_t*>(order.data() + lo), {n}, torch::kInt64).clone();
      torch::Tensor loss = spec.loss(seqs.to(device), epoch, st.rng);
      adam.zero_grad();
      loss.backward();
      adam.step();
      evals += n * spec.evals_per_sequence;
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(loss.item<double>());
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
  h5::Provenance prov;
  prov.format = spec.format;
  prov.producer = cli::program_name() + " (dnf4d 0.1.0)";
  prov.command = job.command;
  prov.config = job.config;
  prov.seed = job.seed;
  {
    h5::Writer w(job.output, prov, job.force);
    write_field(w, f);
    w.commit();
  }
  loop.finish();
  FitReport rep;
  rep.epochs = st.epoch;
  rep.steps = st.step;
  rep.final_loss = st.loss_history.empty() ? 0.0 : st.loss_history.back();
  rep.seconds = seconds;
  rep.points_per_second = seconds > 0 ? evals / seconds : 0.0;
  return rep;
}

}  // namespace dnf::nn::detail
