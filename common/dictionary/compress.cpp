// svd-compress: dictionary construction, fine-tuning and the reconstruction report (compress.hpp).
#include "common/dictionary/compress.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>

#include "common/cli/program.hpp"
#include "common/dictionary/dictionary_file.hpp"
#include "common/dictionary/network.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/checkpoint.hpp"
#include "common/nn/device.hpp"
#include "common/nn/fit_common.hpp"

namespace dnf::dictionary {

using nlohmann::json;
// The samples files and batch drawing are the fields' own (fit-shape, fit-motion).
using nn::detail::draw_indices;
using nn::detail::permutation;
using nn::detail::sequence_name;

namespace {

json require(const json& s, const char* key, const std::string& where) {
  if (!s.contains(key)) throw InputError(std::string("preset has no value for '") + key + "'", where);
  return s[key];
}

torch::Tensor to_tensor(h5::Array<float>&& a) {
  std::vector<int64_t> shape(a.shape.begin(), a.shape.end());
  return torch::from_blob(a.data.data(), shape, torch::kFloat32).clone();
}

void check_finite(const torch::Tensor& t, const std::string& where) {
  if (!torch::isfinite(t).all().item<bool>()) throw InputError("non-finite values", where);
}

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

Data read_data(const CompressJob& job, const FieldConfig& cfg, const h5::Reader& field) {
  Data d;
  const auto field_names = field.read_strings("names");
  const int64_t I = static_cast<int64_t>(field_names.size());
  std::map<std::string, int64_t> index;
  for (int64_t i = 0; i < I; ++i) index[field_names[i]] = i;
  const int64_t Ls = cfg.code_dims[0];
  torch::Tensor fcodes, fshape;
  if (cfg.kind == "shape") {
    fcodes = to_tensor(field.read_f32("codes", {I, Ls}));
  } else {
    const int64_t Lm = cfg.code_dims[1];
    fcodes = to_tensor(field.read_f32("codes", {I, -1, Lm}));
    fshape = to_tensor(field.read_f32("shape_codes", {I, Ls}));
    d.frames = fcodes.size(1);
    check_finite(fshape, field.path() + ": shape_codes");
  }
  check_finite(fcodes, field.path() + ": codes");
  std::map<std::string, std::string> seen;
  std::vector<int64_t> rows;
  for (const auto& path : job.samples) {
    h5::Reader r(path);
    r.expect_format(cfg.kind == "shape" ? "dnf.sdf-samples" : "dnf.motion-samples", 1);
    const std::string name = sequence_name(r);
    if (auto it = seen.find(name); it != seen.end())
      throw InputError("sequence '" + name + "' appears twice (also in " + it->second + ")", path);
    seen[name] = path;
    auto it = index.find(name);
    if (it == index.end())
      throw InputError("sequence '" + name + "' is not one of the field's " + std::to_string(I) + " sequences", path,
                       "svd-compress takes the samples the field was fitted to");
    const int64_t row = it->second;
    rows.push_back(row);
    d.names.push_back(name);
    const int64_t seq = static_cast<int64_t>(d.names.size()) - 1;
    if (cfg.kind == "shape") {
      torch::Tensor x = to_tensor(r.read_f32("points", {-1, 3}));
      const int64_t N = x.size(0);
      if (N == 0) throw InputError("no samples", path + ": points");
      torch::Tensor sdf = to_tensor(r.read_f32("sdf", {N}));
      check_finite(x, path + ": points");
      check_finite(sdf, path + ": sdf");
      torch::Tensor near;
      if (r.has("kind")) {
        const auto k = r.read_u8("kind", {N});
        near = torch::empty({N}, torch::kBool);
        for (int64_t i = 0; i < N; ++i) near[i] = k.data[i] == 1;
      } else {
        near = sdf.abs() < job.settings.clamp;
      }
      d.instances.push_back({x, sdf.unsqueeze(1), near, fcodes[row].clone(), seq, 0});
    } else {
      torch::Tensor pts = to_tensor(r.read_f32("points", {-1, -1, 3}));
      if (pts.size(0) != d.frames)
        throw InputError("samples have " + std::to_string(pts.size(0)) + " frames, the motion field has " +
                             std::to_string(d.frames),
                         path + ": points");
      if (pts.size(1) == 0) throw InputError("no samples", path + ": points");
      check_finite(pts, path + ": points");
      const torch::Tensor x0 = pts[0].contiguous();
      for (int64_t t = 0; t < d.frames; ++t)
        d.instances.push_back({x0, pts[t].contiguous(), torch::Tensor(), torch::cat({fshape[row], fcodes[row][t]}),
                               seq, t});
    }
  }
  const torch::Tensor sel = torch::tensor(rows, torch::kInt64);
  d.codes = fcodes.index_select(0, sel).contiguous();
  if (cfg.kind == "motion") d.shape_codes = fshape.index_select(0, sel).contiguous();
  return d;
}

// Per-instance error over all of its samples. Shape: main = mean |clamp(f) - clamp(sdf)| (the
// quantity both the field and the dictionary are trained on), raw = mean |f - sdf|, near = mean
// |f - sdf| on the near-surface samples. Motion: main = raw = mean |pred - x_t| per coordinate.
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
    const int64_t N = in.x.size(0);
    double sum = 0, sum_raw = 0, sum_near = 0;
    int64_t n_near = 0;
    for (int64_t s = 0; s < N; s += chunk) {
      const int64_t m = std::min(chunk, N - s);
      const torch::Tensor x = in.x.narrow(0, s, m).to(dev).unsqueeze(0);
      const torch::Tensor y = model(static_cast<int64_t>(i), x)[0].cpu();
      const torch::Tensor target = in.target.narrow(0, s, m);
      const torch::Tensor err = (y - target).abs();
      sum_raw += err.sum().item<double>();
      sum += shape ? (y.clamp(-clamp, clamp) - target.clamp(-clamp, clamp)).abs().sum().item<double>()
                   : err.sum().item<double>();
      if (shape) {
        const torch::Tensor nm = in.near.narrow(0, s, m);
        sum_near += err.squeeze(1).masked_select(nm).sum().item<double>();
        n_near += nm.sum().item<int64_t>();
      }
    }
    e.main.push_back(sum / double(N * in.target.size(1)));
    e.raw.push_back(sum_raw / double(N * in.target.size(1)));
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
    c.k = require(s, "k", where).get<int64_t>();
    c.r = require(s, "r", where).get<int64_t>();
    c.epochs = require(s, "epochs", where).get<int64_t>();
    c.lr = require(s, "lr", where).get<double>();
    c.lr_interval = require(s, "lr_interval", where).get<int64_t>();
    c.lr_factor = require(s, "lr_factor", where).get<double>();
    c.residual_init_std = require(s, "residual_init_std", where).get<double>();
    c.batch_instances = require(s, "batch_instances", where).get<int64_t>();
    c.points_per_instance = require(s, "points_per_instance", where).get<int64_t>();
    if (kind == "shape") c.clamp = s.value("clamp", 0.1);
    if (kind == "motion") c.loss = s.value("loss", std::string("l1"));
  } catch (const json::type_error& e) {
    throw InputError(std::string("preset value of the wrong type: ") + e.what(), where);
  }
  auto bad = [&](const std::string& what) { throw UsageError(where + ": " + what); };
  if (c.k <= 0) bad("k must be positive");
  if (c.r < 0) bad("r must not be negative");
  if (c.epochs < 0) bad("epochs must not be negative");
  if (!(c.lr > 0)) bad("lr must be positive");
  if (c.lr_interval <= 0) bad("lr_interval must be positive");
  if (!(c.lr_factor > 0)) bad("lr_factor must be positive");
  if (!(c.residual_init_std >= 0)) bad("residual_init_std must not be negative");
  if (c.batch_instances <= 0 || c.points_per_instance <= 0) bad("batch_instances and points_per_instance must be positive");
  if (!(c.clamp > 0)) bad("clamp must be positive");
  if (c.loss != "l1" && c.loss != "mse") bad("loss must be l1 or mse");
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

std::string field_kind(const std::string& path) {
  h5::Reader r(path);
  const std::string fmt = r.format();
  if (fmt != "dnf.shape-field" && fmt != "dnf.motion-field")
    throw InputError("not a field file: format is '" + fmt + "', expected dnf.shape-field or dnf.motion-field", path,
                     "--field takes the output of fit-shape or fit-motion");
  r.expect_format(fmt, 1);
  if (!r.has_attr("", "network")) throw InputError("missing attribute network", path);
  const FieldConfig c = FieldConfig::from_json(r.attr("", "network"), path + ": network");
  if ("dnf." + c.kind + "-field" != fmt)
    throw InputError("network kind '" + c.kind + "' does not match format " + fmt, path);
  return c.kind;
}

CompressReport svd_compress(const CompressJob& job) {
  const CompressSettings& s = job.settings;
  if (job.samples.empty()) throw UsageError("no sample files given");
  io::check_output_path(job.output, job.force);
  nn::configure_threads(job.threads);
  const torch::Device dev = nn::select_device(job.device);

  const std::string kind = field_kind(job.field);
  const h5::Reader field(job.field);
  const FieldWeights fw = read_field_weights(field);
  const FieldConfig& cfg = fw.config;
  const bool shape = kind == "shape";
  Data data = read_data(job, cfg, field);
  const int64_t I = static_cast<int64_t>(data.instances.size());

  torch::manual_seed(job.seed);
  DictionaryNetwork net(fw, s.k, s.r, s.residual_init_std);
  const auto layout = net->token_layout();
  const int64_t Dc = net->coeff_dim();
  {
    std::string e;
    for (size_t l = 0; l < net->energy().size(); ++l) {
      char b[48];
      std::snprintf(b, sizeof b, "%s%zu:%.4f", l ? " " : "", l, net->energy()[l]);
      e += b;
    }
    cli::info("dictionary k " + std::to_string(s.k) + ", r " + std::to_string(s.r) + ", feature " +
              std::to_string(feature_dim(layout)) + " values; energy kept per layer " + e);
  }

  // Per-instance coefficients (I, Dc), all starting at [log s, 0].
  torch::Tensor coeffs = net->initial_coefficients().unsqueeze(0).repeat({I, 1}).contiguous();
  std::vector<torch::Tensor> codes_v;
  for (const auto& in : data.instances) codes_v.push_back(in.code);
  const torch::Tensor codes = torch::stack(codes_v).to(dev);  // (I, C)
  FieldWeights fw_dev = fw;
  for (auto& w : fw_dev.weight) w = w.to(dev);
  for (auto& b : fw_dev.bias) b = b.to(dev);
  net->to(dev);
  coeffs = coeffs.to(dev);

  auto dict_model = [&](int64_t i, const torch::Tensor& x) {
    return net->forward(codes.narrow(0, i, 1), coeffs.narrow(0, i, 1), x, EvalPath::kAuto);
  };
  const Errors e_field = measure(data.instances, shape, s.clamp, dev, [&](int64_t i, const torch::Tensor& x) {
    return field_forward(fw_dev, codes.narrow(0, i, 1), x);
  });
  const Errors e_before = measure(data.instances, shape, s.clamp, dev, dict_model);

  // Fine-tune: shared residual factors and per-instance coefficients; U, V^T, bias frozen.
  coeffs.requires_grad_(true);
  std::vector<torch::Tensor> params = net->parameters();
  params.push_back(coeffs);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(s.lr));
  nn::Checkpoint ckpt(nn::checkpoint_path(job.checkpoint, job.output));
  ckpt.add("dictionary", *net);
  ckpt.add("optimizer", adam);
  ckpt.add("coefficients", coeffs);
  const json fingerprint = {{"format", dict_format(kind)}, {"network", cfg.to_json()}, {"k", s.k},
                            {"r", s.r},       {"names", data.names}, {"seed", job.seed},
                            {"batch", s.batch_instances}, {"points", s.points_per_instance}};
  nn::TrainingLoop loop(ckpt, job.checkpoint, fingerprint, job.seed);
  loop.start();
  nn::TrainingState& st = loop.state();
  const int64_t B = std::min<int64_t>(s.batch_instances, I);
  const int64_t P = s.points_per_instance;
  const int64_t steps_per_epoch = (I + B - 1) / B;
  const EvalPath path = job.path == EvalPath::kAuto ? choose_path(layer_shapes(cfg), net->ranks(), s.r, P) : job.path;
  cli::Progress progress("svd-compress", s.epochs);
  const double t0 = cli::now_seconds();
  int64_t steps = 0, evals = 0;
  for (; st.epoch < s.epochs; loop.end_epoch()) {
    const int64_t epoch = st.epoch;
    for (auto& g : adam.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(s.lr * s.lr_scale(epoch));
    std::mt19937_64 erng = nn::epoch_rng(job.seed, epoch);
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
      const torch::Tensor x = torch::stack(xs).to(dev), y = torch::stack(ys).to(dev);
      const torch::Tensor pred =
          net->forward(codes.index_select(0, ids), coeffs.index_select(0, ids), x, path);
      torch::Tensor loss;
      if (shape)
        loss = (pred.clamp(-s.clamp, s.clamp) - y.clamp(-s.clamp, s.clamp)).abs().mean() / s.clamp;
      else
        loss = s.loss == "mse" ? (pred - y).pow(2).mean() : (pred - y).abs().mean();
      adam.zero_grad();
      loss.backward();
      adam.step();
      ++steps;
      evals += n * P;
      if (job.on_step) job.on_step(st.step + 1);
      loop.end_step(loss.item<double>());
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
  coeffs = coeffs.detach();
  const Errors e_after = measure(data.instances, shape, s.clamp, dev, dict_model);

  // Outputs: features [code | coefficients] per instance.
  const torch::Tensor coeffs_cpu = coeffs.cpu();
  DictionaryOutput out;
  out.names = data.names;
  out.energy = net->energy();
  out.loss = st.loss_history;
  const int64_t S = static_cast<int64_t>(data.names.size());
  if (shape) {
    out.features = torch::cat({data.codes, coeffs_cpu}, 1);
    out.codes = data.codes;
    out.error_field = torch::tensor(std::vector<float>(e_field.main.begin(), e_field.main.end()));
    out.error_before = torch::tensor(std::vector<float>(e_before.main.begin(), e_before.main.end()));
    out.error_after = torch::tensor(std::vector<float>(e_after.main.begin(), e_after.main.end()));
  } else {
    out.features = torch::cat({data.codes, coeffs_cpu.view({S, data.frames, Dc})}, 2);
    out.codes = data.codes;
    out.shape_codes = data.shape_codes;
    auto grid = [&](const std::vector<double>& v) {
      return torch::tensor(std::vector<float>(v.begin(), v.end())).view({S, data.frames});
    };
    out.error_field = grid(e_field.main);
    out.error_before = grid(e_before.main);
    out.error_after = grid(e_after.main);
  }
  CompressReport rep;
  rep.kind = kind;
  rep.instances = I;
  rep.feature_dim = feature_dim(layout);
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
            {"epochs", rep.epochs}};
  if (shape) {
    q["clamp"] = s.clamp;
    q["sdf_l1"] = {{"field", mean(e_field.raw)}, {"before", mean(e_before.raw)}, {"after", mean(e_after.raw)}};
    q["sdf_l1_near_surface"] = {
        {"field", mean(e_field.near)}, {"before", mean(e_before.near)}, {"after", mean(e_after.near)}};
  }
  rep.quality = q;
  out.quality = q;

  h5::Provenance prov;
  prov.format = dict_format(kind);
  prov.producer = cli::program_name() + " (dnf4d 0.1.0)";
  prov.command = job.command;
  prov.config = job.config;
  prov.seed = job.seed;
  {
    h5::Writer w(job.output, prov, job.force);
    write_dictionary_file(w, net, out);
    w.commit();
  }
  loop.finish();
  return rep;
}

}  // namespace dnf::dictionary
