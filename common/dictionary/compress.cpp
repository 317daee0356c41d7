// svd-compress: dictionary construction, fine-tuning and the reconstruction report (compress.hpp).
#include "common/dictionary/compress.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>

#include "common/cli/program.hpp"
#include "common/dictionary/network.hpp"
#include "common/formats/dictionary_file.hpp"
#include "common/formats/field_file.hpp"
#include "common/formats/samples.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/checkpoint.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/fit_common.hpp"
#include "common/nn/step.hpp"
#include "common/nn/tensor_io.hpp"

namespace dnf::dictionary {

using nlohmann::json;
// The samples files and batch drawing are the fields' own (fit-shape, fit-motion).
using nn::detail::draw_indices;

// A measurement pass evaluates about this many samples at most: each instance's share (at least
// kMeasuredMinimum) evenly spaced through the samples' order, which keeps the file's proportions
// of uniform and near-surface samples. The demo's shapes (19 x 32,000) are measured whole; its
// motion frames (304 x 20,000, three passes: 43 s of the stage) 4,096 each, which moved the
// mean errors by less than 0.2%.
namespace {
constexpr int64_t kMeasuredTotal = int64_t(1) << 20;
constexpr int64_t kMeasuredMinimum = 4096;
}  // namespace

std::vector<int64_t> measured_rows(int64_t N, size_t instances) {
  const int64_t share = std::max(kMeasuredMinimum, kMeasuredTotal / std::max<int64_t>(1, int64_t(instances)));
  const int64_t n = std::min(N, share);
  std::vector<int64_t> rows(size_t(std::max<int64_t>(0, n)));
  for (int64_t j = 0; j < n; ++j) rows[size_t(j)] = N <= share ? j : j * N / share;
  return rows;
}

namespace {

using nn::to_tensor;

// What one instance is trained and measured against. Shape: x = sample points (N, 3),
// target = sdf (N, 1), near = near-surface mask. Motion: x = frame-0 points (N, 3) (shared by
// the frames of a sequence), target = that frame's points (N, 3).
struct Instance {
  torch::Tensor x, target, near;
  torch::Tensor code;  // the network's code input: [z_s] or [z_s, z_m^t]
  int64_t sequence = 0, frame = 0;
};

struct Data {
  std::vector<std::string> names;  // per sequence, in input order
  std::vector<Instance> instances;
  torch::Tensor codes, shape_codes;  // as stored: (S, Ls) / (S, F, Lm) and (S, Ls)
  int64_t frames = 1;
};

Data read_data(const CompressJob& job, const nn::Field& field, const std::string& field_path) {
  Data d;
  const FieldConfig& cfg = field.config;
  const int64_t I = static_cast<int64_t>(field.names.size());
  std::map<std::string, int64_t> index;
  for (int64_t i = 0; i < I; ++i) index[field.names[i]] = i;
  if (cfg.kind == "motion") d.frames = field.codes.size(1);
  std::map<std::string, std::string> seen;
  std::vector<int64_t> rows;
  for (const auto& path : job.samples) {
    const h5::Reader r(path);
    formats::SdfSamplesFile sdf;
    formats::MotionSamplesFile motion;
    if (cfg.kind == "shape") sdf = formats::read_sdf_samples(r);
    else motion = formats::read_motion_samples(r);
    const std::string name = cfg.kind == "shape" ? sdf.name : motion.name;
    if (auto it = seen.find(name); it != seen.end())
      throw InputError("sequence '" + name + "' appears twice (also in " + it->second + ")", path);
    seen[name] = path;
    auto it = index.find(name);
    if (it == index.end())
      throw InputError("sequence '" + name + "' is not one of the field's " + std::to_string(I) + " sequences", path,
                       "svd-compress takes the samples the field was fitted to (" + field_path + ")");
    const int64_t row = it->second;
    rows.push_back(row);
    d.names.push_back(name);
    const int64_t seq = static_cast<int64_t>(d.names.size()) - 1;
    if (cfg.kind == "shape") {
      const int64_t N = sdf.samples.size();
      torch::Tensor x = torch::from_blob(sdf.samples.points.data(), {N, 3}, torch::kFloat32).clone();
      torch::Tensor y = torch::from_blob(sdf.samples.sdf.data(), {N, 1}, torch::kFloat32).clone();
      torch::Tensor near = torch::from_blob(sdf.samples.kind.data(), {N}, torch::kUInt8).eq(formats::kNearSample);
      d.instances.push_back({x, y, near, field.codes[row].clone(), seq, 0});
    } else {
      const int64_t F = motion.samples.frames, N = motion.samples.surface.size();
      if (F != d.frames)
        throw InputError("samples have " + std::to_string(F) + " frames, the motion field has " +
                             std::to_string(d.frames),
                         path + ": points");
      const torch::Tensor pts = torch::from_blob(motion.samples.points.data(), {F, N, 3}, torch::kFloat32).clone();
      const torch::Tensor x0 = pts[0].contiguous();
      for (int64_t t = 0; t < d.frames; ++t)
        d.instances.push_back({x0, pts[t].contiguous(), torch::Tensor(),
                               torch::cat({field.shape_codes[row], field.codes[row][t]}), seq, t});
    }
  }
  const torch::Tensor sel = torch::tensor(rows, torch::kInt64);
  d.codes = field.codes.index_select(0, sel).contiguous();
  if (cfg.kind == "motion") d.shape_codes = field.shape_codes.index_select(0, sel).contiguous();
  return d;
}

// The code-only field at x (1, P, 3) for codes (1, C): what the dictionary is compared against.
torch::Tensor field_eval(nn::FieldMLP& net, const torch::Tensor& codes, const torch::Tensor& x) {
  const FieldConfig& c = net->config();
  const torch::Tensor y = net->forward(codes.unsqueeze(1), nn::positional_encoding(x, c.frequencies)).squeeze(1);
  return c.output == "offset" ? x + y : y;
}

// Per-instance error over its measured samples (measured_rows). Shape: main = mean |clamp(f) -
// clamp(sdf)| (the quantity both the field and the dictionary are trained on), raw = mean |f -
// sdf|, near = mean |f - sdf| on the near-surface samples. Motion: main = raw = mean |pred -
// x_t| per coordinate.
// `model(i, x)` evaluates instance i at x (1, n, 3).
struct Errors {
  std::vector<double> main, raw, near;
};

template <class Model>
Errors measure(const std::vector<Instance>& inst, bool shape, double clamp, torch::Device dev, Model&& model) {
  torch::NoGradGuard ng;
  Errors e;
  const int64_t chunk = 32768;
  for (size_t i = 0; i < inst.size(); ++i) {
    const auto& in = inst[i];
    const torch::Tensor rows = torch::tensor(measured_rows(in.x.size(0), inst.size()), torch::kLong);
    const torch::Tensor xs = in.x.index_select(0, rows), targets = in.target.index_select(0, rows);
    const torch::Tensor nears = shape ? in.near.index_select(0, rows) : torch::Tensor();
    const int64_t N = rows.size(0);
    double sum = 0, sum_raw = 0, sum_near = 0;
    int64_t n_near = 0;
    for (int64_t s = 0; s < N; s += chunk) {
      const int64_t m = std::min(chunk, N - s);
      const torch::Tensor x = xs.narrow(0, s, m).to(dev).unsqueeze(0);
      const torch::Tensor y = model(static_cast<int64_t>(i), x)[0].cpu();
      const torch::Tensor target = targets.narrow(0, s, m);
      const torch::Tensor err = (y - target).abs();
      sum_raw += err.sum().item<double>();
      sum += shape ? (y.clamp(-clamp, clamp) - target.clamp(-clamp, clamp)).abs().sum().item<double>()
                   : err.sum().item<double>();
      if (shape) {
        const torch::Tensor nm = nears.narrow(0, s, m);
        sum_near += err.squeeze(1).masked_select(nm).sum().item<double>();
        n_near += nm.sum().item<int64_t>();
      }
    }
    e.main.push_back(sum / double(N * targets.size(1)));
    e.raw.push_back(sum_raw / double(N * targets.size(1)));
    e.near.push_back(n_near > 0 ? sum_near / double(n_near) : 0.0);
  }
  return e;
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

}  // namespace


CompressSettings CompressSettings::from_json(const json& s, const std::string& kind, const std::string& where) {
  CompressSettings c;
  try {
    c.k = s.at("k");
    c.r = s.at("r");
    c.epochs = s.at("epochs");
    c.lr = s.at("lr");
    c.lr_interval = s.at("lr_interval");
    c.lr_factor = s.at("lr_factor");
    c.residual_init_std = s.at("residual_init_std");
    c.batch_instances = s.at("batch_instances");
    c.points_per_instance = s.at("points_per_instance");
    c.svd_reg = s.at("svd_reg");
    c.precision = s.at("precision");
    if (kind == "shape") c.clamp = s.at("clamp");
    if (kind == "motion") c.loss = s.at("loss");
  } catch (const json::exception& e) {
    throw InputError(std::string("preset section is incomplete or mistyped: ") + e.what(), where);
  }
  return c;
}

double CompressSettings::lr_scale(int64_t epoch) const {
  return std::pow(lr_factor, static_cast<double>(epoch / lr_interval));
}

json report_json(const CompressReport& r) {
  return {{"kind", r.kind},
          {"instances", r.instances},
          {"feature_dim", r.feature_dim},
          {"token_lengths", r.token_lengths},
          {"energy", r.energy},
          {"quality", r.quality},
          {"epochs", r.epochs},
          {"steps", r.steps},
          {"seconds", r.seconds},
          {"steps_per_second", r.steps_per_second},
          {"points_per_second", r.points_per_second}};
}

std::string field_kind(const std::string& path) { return formats::field_file_kind(h5::Reader(path)); }

CompressReport svd_compress(const CompressJob& job) {
  CompressSettings s = job.settings;
  if (job.variant != "dnf" && job.variant != "svd" && job.variant != "latent")
    throw UsageError("--variant must be dnf, svd or latent (got " + job.variant + ")");
  const bool based = !job.dictionary.empty();
  formats::DictionaryFile base;
  std::string variant = job.variant;
  if (based) {
    if (job.variant != "dnf") throw UsageError("--variant comes from --dictionary (give one of them)");
    base = formats::read_dictionary_file(job.dictionary);
    variant = base.variant;
    s.k = base.k;
    s.r = base.r;
  }
  const bool shared = variant != "dnf";
  if (shared) {
    s.r = 0;
    s.epochs = 0;
  }
  if (job.samples.empty()) throw UsageError("no sample files given");
  io::check_output_path(job.output, job.force);
  nn::configure_threads(job.threads);
  const torch::Device dev = nn::select_device(job.device);

  nn::Field field = nn::read_field(job.field);
  const FieldConfig& cfg = field.config;
  const std::string kind = cfg.kind;
  const bool shape = kind == "shape";
  Data data = read_data(job, field, job.field);
  if (variant == "latent" && !based)
    for (const auto& l : cfg.layer_shapes()) s.k = std::max(s.k, std::min(l.out, l.in));
  const int64_t I = static_cast<int64_t>(data.instances.size());

  torch::manual_seed(job.seed);
  DictionaryNetwork net{nullptr};
  torch::Tensor start_coeffs;  // (Dc): where every instance's coefficients start
  if (based) {
    if (base.config.to_json() != cfg.to_json())
      throw InputError("the dictionary was made from another network than this field's", job.dictionary,
                       "fit the new instances with fit-shape/fit-motion --codes-only --field of the run");
    net = DictionaryNetwork(cfg, s.k, s.r);
    net->load(base.layers);
    for (auto& p : net->parameters()) p.requires_grad_(false);
    if (shared) {
      start_coeffs = torch::from_blob(base.shared_coefficients.data.data(), {net->coeff_dim()}, torch::kFloat32).clone();
    } else {
      // The mean of the dictionary's own instances: where the priors saw the coefficients.
      const int64_t D = base.feature_dim(), C = D - net->coeff_dim();  // [code | coefficients]
      const torch::Tensor f = torch::from_blob(base.features.data.data(), {base.features.size() / D, D}, torch::kFloat32);
      start_coeffs = f.narrow(1, C, D - C).mean(0).contiguous().clone();
    }
  } else {
    net = DictionaryNetwork(field.net, s.k, s.r, s.residual_init_std);
    start_coeffs = net->initial_coefficients();
  }
  const auto layout = shared ? formats::code_layout(cfg) : net->token_layout();
  const int64_t Dc = net->coeff_dim();
  {
    std::string e;
    for (size_t l = 0; l < net->energy().size(); ++l) {
      char b[48];
      std::snprintf(b, sizeof b, "%s%zu:%.4f", l ? " " : "", l, net->energy()[l]);
      e += b;
    }
    cli::info("dictionary k " + std::to_string(s.k) + ", r " + std::to_string(s.r) + ", feature " +
              std::to_string(formats::layout_size(layout)) + " values; energy kept per layer " + e);
  }

  // Per-instance coefficients (I, Dc), all starting at [log s, 0] (or the base dictionary's mean).
  torch::Tensor coeffs = start_coeffs.unsqueeze(0).repeat({I, 1}).contiguous();
  std::vector<torch::Tensor> codes_v;
  for (const auto& in : data.instances) codes_v.push_back(in.code);
  const torch::Tensor codes = torch::stack(codes_v).to(dev);  // (I, C)
  field.net->to(dev);
  for (auto& p : field.net->parameters()) p.requires_grad_(false);
  net->to(dev);
  coeffs = coeffs.to(dev);

  auto dict_model = [&](int64_t i, const torch::Tensor& x) {
    return net->forward(codes.narrow(0, i, 1), coeffs.narrow(0, i, 1), x, EvalPath::kAuto);
  };
  const Errors e_field = measure(data.instances, shape, s.clamp, dev, [&](int64_t i, const torch::Tensor& x) {
    return field_eval(field.net, codes.narrow(0, i, 1), x);
  });
  const Errors e_before = measure(data.instances, shape, s.clamp, dev, dict_model);

  // Fine-tune: shared residual factors and per-instance coefficients; U, V^T, bias frozen.
  coeffs.requires_grad_(true);
  // Trained and all-reduced: the shared residual (frozen with --dictionary) and the coefficients.
  const std::vector<torch::Tensor> dense = based ? std::vector<torch::Tensor>{} : net->parameters();
  std::vector<torch::Tensor> params = dense;
  params.push_back(coeffs);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(s.lr));
  nn::Checkpoint ckpt(nn::checkpoint_path(job.checkpoint, job.output));
  ckpt.add("dictionary", *net);
  ckpt.add("optimizer", adam);
  ckpt.add("coefficients", coeffs);
  const json fingerprint = {{"format", formats::dictionary_format(kind)}, {"network", cfg.to_json()}, {"k", s.k},
                            {"r", s.r},       {"names", data.names}, {"seed", job.seed},
                            {"batch", s.batch_instances}, {"points", s.points_per_instance}};
  nn::StepRunner runner(job.scale, dev, "point evaluations");
  nn::TrainingLoop loop(ckpt, job.checkpoint, fingerprint, job.seed);
  loop.set_writer(runner.is_root());
  loop.start();
  nn::TrainingState& st = loop.state();
  const int64_t B = std::min<int64_t>(s.batch_instances, I);
  const int64_t P = s.points_per_instance;
  const int64_t steps_per_epoch = (I + B - 1) / B;
  const EvalPath path = job.path == EvalPath::kAuto ? choose_path(cfg.layer_shapes(), net->ranks(), s.r, P) : job.path;
  // Memory: every row keeps the layer activations (twice as many values on the factorised path);
  // the composed path also keeps each instance's composed weights and their gradients.
  double composed_values = 0;
  for (const auto& l : cfg.layer_shapes()) composed_values += double(l.out) * double(l.in);
  const double row_bytes = nn::detail::field_bytes_per_row(cfg, torch::kFloat32) * (path == EvalPath::kFactorised ? 2 : 1);
  const double fixed_bytes = 16.0 * double(coeffs.numel() + nn::parameter_count(*net)) +
                             (path == EvalPath::kComposed ? 12.0 * composed_values * double(B) : 0.0);
  // The steps in the preset's precision; the errors before and after are measured in float32.
  net->set_compute_type(nn::compute_type_for(s.precision, dev));
  nn::use_threads_for(net->compute_type(), dev);
  cli::Progress progress("svd-compress", s.epochs);
  const double t0 = cli::now_seconds();
  int64_t steps = 0, evals = 0;
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    for (auto& g : adam.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(s.lr * s.lr_scale(epoch));
    Rng erng = nn::epoch_rng(job.seed, epoch);
    const std::vector<int64_t> order = permutation(I, erng);
    for (int64_t b = st.epoch_step; b < steps_per_epoch; ++b) {
      const int64_t lo = b * B, n = std::min(B, I - lo);
      std::vector<torch::Tensor> xs, ys;
      for (int64_t j = 0; j < n; ++j) {
        const Instance& in = data.instances[order[lo + j]];
        const torch::Tensor idx = draw_indices(in.x.size(0), P, st.rng);
        xs.push_back(in.x.index_select(0, idx));
        ys.push_back(in.target.index_select(0, idx));
      }
      const torch::Tensor ids =
          torch::from_blob(const_cast<int64_t*>(order.data() + lo), {n}, torch::kInt64).clone().to(dev);
      const torch::Tensor x = torch::stack(xs).to(dev), y = torch::stack(ys).to(dev);  // (n, P, 3), (n, P, D)
      const double denominator = double(y.numel()) * (shape ? s.clamp : 1.0);
      adam.zero_grad();
      const double local = runner.backward(runner.plan(n, 1, P, row_bytes, fixed_bytes), [&](const nn::Chunk& c) {
        const torch::Tensor rows = ids.narrow(0, c.item_lo, c.items());
        const torch::Tensor xc = x.narrow(0, c.item_lo, c.items()).narrow(1, c.point_lo, c.points());
        const torch::Tensor yc = y.narrow(0, c.item_lo, c.items()).narrow(1, c.point_lo, c.points());
        const torch::Tensor pred = net->forward(codes.index_select(0, rows), coeffs.index_select(0, rows), xc, path);
        // The batch's mean (shape: clamped L1 divided by the clamp), this chunk's share.
        torch::Tensor err;
        if (shape) err = (pred.clamp(-s.clamp, s.clamp) - yc.clamp(-s.clamp, s.clamp)).abs();
        else err = s.loss == "mse" ? (pred - yc).pow(2) : (pred - yc).abs();
        return err.sum() / denominator;
      });
      // The penalty belongs to the step, not to a micro-batch or a rank: added once, on the root.
      if (s.svd_reg > 0 && s.r > 0 && !based && runner.is_root()) (s.svd_reg * net->residual_overlap()).backward();
      const auto step = runner.reduce(local, dense, {{coeffs, ids}});
      adam.step();
      ++steps;
      evals += n * P;
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(step.loss, step.interrupted);
    }
    const double el = cli::now_seconds() - t0;
    char status[128];
    const double m = st.loss_history.empty() ? 0.0 : st.loss_history.back();
    std::snprintf(status, sizeof status, "loss %.5f, %.3g points/s", st.epoch_step > 0 ? st.epoch_loss_sum / st.epoch_step : m,
                  el > 0 ? evals / el : 0.0);
    progress.update(epoch + 1, status);
  }
  const double seconds = cli::now_seconds() - t0;
  progress.finish();
  net->set_compute_type(torch::kFloat32);
  nn::use_threads_for(torch::kFloat32, dev);
  coeffs = coeffs.detach();
  if (!shared) {
    // How far fine-tuning moved the instances (docs/pipeline.md compares runs by it).
    const torch::Tensor d2 = (coeffs - start_coeffs.to(dev).unsqueeze(0)).pow(2).sum(1);
    char b[160];
    std::snprintf(b, sizeof b, "coefficients' squared distance from their start: mean %.4g, largest %.4g",
                  d2.mean().item<double>(), d2.max().item<double>());
    cli::info(b);
  }
  // Without fine-tuning (0 epochs: the svd and latent variants) nothing changed since "before".
  const Errors e_after = s.epochs == 0 ? e_before : measure(data.instances, shape, s.clamp, dev, dict_model);

  // Outputs: features [code | coefficients] per instance.
  const torch::Tensor coeffs_cpu = coeffs.cpu();
  formats::DictionaryFile out;
  out.config = cfg;
  out.k = s.k;
  out.r = s.r;
  out.layout = layout;
  out.variant = variant;
  if (shared) out.shared_coefficients = nn::to_array(start_coeffs);
  out.layers = net->layers();
  out.names = data.names;
  out.energy = net->energy();
  out.loss.assign(st.loss_history.begin(), st.loss_history.end());
  const int64_t S = static_cast<int64_t>(data.names.size());
  const auto per_instance = [&](const std::vector<double>& v) {
    const torch::Tensor t = torch::tensor(std::vector<float>(v.begin(), v.end()));
    return nn::to_array(shape ? t : t.view({S, data.frames}));
  };
  out.codes = nn::to_array(data.codes);
  if (shared) out.features = nn::to_array(data.codes);
  else if (shape) out.features = nn::to_array(torch::cat({data.codes, coeffs_cpu}, 1));
  else out.features = nn::to_array(torch::cat({data.codes, coeffs_cpu.view({S, data.frames, Dc})}, 2));
  if (!shape) out.shape_codes = nn::to_array(data.shape_codes);
  out.quality_field = per_instance(e_field.main);
  out.quality_before = per_instance(e_before.main);
  out.quality_after = per_instance(e_after.main);
  CompressReport rep;
  rep.kind = kind;
  rep.instances = I;
  rep.feature_dim = formats::layout_size(layout);
  for (const auto& p : layout) rep.token_lengths.push_back(p.length);
  rep.energy = net->energy();
  rep.metric = shape ? "sdf_l1_clamped" : "position_l1";
  rep.error_field = mean(e_field.main);
  rep.error_before = mean(e_before.main);
  rep.error_after = mean(e_after.main);
  rep.epochs = st.epoch;
  rep.steps = st.step;
  rep.seconds = seconds;
  rep.steps_per_second = seconds > 0 ? steps / seconds : 0.0;
  rep.points_per_second = seconds > 0 ? evals / seconds : 0.0;
  json q = {{"metric", rep.metric},
            {"field", rep.error_field},
            {"before", rep.error_before},
            {"after", rep.error_after},
            {"instances", I},
            {"epochs", rep.epochs},
            {"variant", variant}};
  if (shape) {
    q["clamp"] = s.clamp;
    q["sdf_l1"] = {{"field", mean(e_field.raw)}, {"before", mean(e_before.raw)}, {"after", mean(e_after.raw)}};
    q["sdf_l1_near_surface"] = {
        {"field", mean(e_field.near)}, {"before", mean(e_before.near)}, {"after", mean(e_after.near)}};
  }
  rep.quality = q;
  out.quality = q;
  if (runner.is_root()) {
    h5::Writer w(job.output, cli::provenance(job.config, job.seed, job.command), job.force);
    formats::write_dictionary_file(w, out);
    w.commit();
  }
  loop.finish();
  if (runner.is_root()) cli::info(runner.peak_memory());
  return rep;
}

}  // namespace dnf::dictionary
