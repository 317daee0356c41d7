// fit-shape: the shape auto-decoder of docs/stages.md, fit-shape (codes + encoding -> tanh SDF) fitted to
// dnf.sdf-samples files, or new codes against a frozen shape field.
#include <cmath>

#include "common/cli/program.hpp"
#include "common/formats/field_file.hpp"
#include "common/formats/samples.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/nn/device.hpp"
#include "common/nn/encoding.hpp"
#include "common/nn/fit_common.hpp"

namespace dnf::nn {

namespace {
struct SdfSet {
  std::string name;
  torch::Tensor points;  // (N, 3)
  torch::Tensor sdf;     // (N)
};

SdfSet read_sdf_set(const std::string& path) {
  formats::SdfSamplesFile f = formats::read_sdf_samples(path);
  const int64_t n = f.samples.size();
  SdfSet s;
  s.name = f.name;
  s.points = torch::from_blob(f.samples.points.data(), {n, 3}, torch::kFloat32).clone();
  s.sdf = torch::from_blob(f.samples.sdf.data(), {n}, torch::kFloat32).clone();
  return s;
}
}  // namespace

FitReport fit_shape(const FitJob& job) {
  if (job.inputs.empty()) throw UsageError("no SDF-samples inputs");
  io::check_output_path(job.output, job.force);
  configure_threads(job.threads);
  const torch::Device device = select_device(job.device);
  const FitSettings& s = job.settings;

  std::vector<SdfSet> sets;
  Field f;
  for (const auto& p : job.inputs) {
    sets.push_back(read_sdf_set(p));
    f.names.push_back(sets.back().name);
  }
  detail::check_unique_names(f.names, job.inputs);
  const int64_t I = static_cast<int64_t>(sets.size());

  if (job.codes_only) {
    if (job.field.empty()) throw UsageError("--codes-only needs --field SHAPE-FIELD.h5");
    Field base = read_field(job.field, "shape");
    f.config = base.config;
    f.net = base.net;
  } else {
    f.config.kind = "shape";
    f.config.code_dims = {s.code_dim};
    f.config.frequencies = s.frequencies;
    f.config.width = s.width;
    f.config.depth = s.depth;
    f.config.skip_layer = s.skip_layer;
    f.config.output_dim = 1;
    f.config.output = "tanh";
    f.config.weight_norm = true;
    f.config.validate("shape_field settings");
    torch::manual_seed(job.seed);
    f.net = FieldMLP(f.config);
  }
  const int64_t L = f.config.code_dims[0];
  f.net->to(device);
  f.net->set_compute_type(compute_type_for(s.precision, device));
  use_threads_for(f.net->compute_type(), device);
  if (f.net->compute_type() == torch::kBFloat16) cli::info("hidden layers compute in bfloat16 (precision " + s.precision + ")");
  f.codes = detail::random_normal({I, L}, 1.0 / L, job.seed, job.codes_only ? 2 : 1).to(device);

  std::vector<torch::Tensor> points, sdfs;
  for (auto& set : sets) {
    points.push_back(set.points.to(device));
    sdfs.push_back(set.sdf.to(device));
  }
  const int64_t P = s.points_per_sequence;
  const double clamp = s.clamp;
  const int64_t F = f.config.frequencies;

  detail::TrainSpec spec;
  spec.job = &job;
  spec.field = &f;
  spec.format = formats::field_format("shape");
  spec.instances = I;
  spec.draw = [&](const torch::Tensor& seqs, Rng& rng) {
    const torch::Tensor seqs_cpu = seqs.cpu();
    const int64_t* id = seqs_cpu.data_ptr<int64_t>();
    std::vector<torch::Tensor> x, y;
    for (int64_t i = 0; i < seqs_cpu.numel(); ++i) {
      const torch::Tensor idx = detail::draw_indices(points[id[i]].size(0), P, rng).to(device);
      x.push_back(points[id[i]].index_select(0, idx));
      y.push_back(sdfs[id[i]].index_select(0, idx));
    }
    const int64_t B = seqs_cpu.numel();
    return detail::FitBatch{seqs, torch::stack(x), torch::stack(y).view({B, 1, P, 1})};  // (B, P, 3), (B, 1, P, 1)
  };
  spec.chunk_loss = [&](const detail::FitBatch& b, const Chunk& c, int64_t epoch) {
    const int64_t B = b.seqs.size(0);
    const torch::Tensor rows = b.seqs.narrow(0, c.item_lo, c.items());
    const torch::Tensor xs = b.x.narrow(0, c.item_lo, c.items()).narrow(1, c.point_lo, c.points());
    const torch::Tensor ys = b.y.narrow(0, c.item_lo, c.items()).narrow(2, c.point_lo, c.points());
    const torch::Tensor z = f.codes.index_select(0, rows);  // (n, L)
    const torch::Tensor pred = f.net->forward(z.unsqueeze(1), positional_encoding(xs, F)).reshape_as(ys);
    // mean |clamp(f) - clamp(sdf)| over the batch's B x P samples, this chunk's share.
    torch::Tensor loss = (pred.clamp(-clamp, clamp) - ys.clamp(-clamp, clamp)).abs().sum() / double(B * P);
    // The code term once per sequence: mean over the batch of |z|^2 / L.
    if (c.first_of_item_frame())
      loss = loss + z.pow(2).sum() * (s.reg_weight(epoch) / static_cast<double>(L) / double(B));
    return loss;
  };
  return detail::train(spec, device);
}

}  // namespace dnf::nn
