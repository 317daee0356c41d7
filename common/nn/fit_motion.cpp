// fit-motion: the motion auto-decoder of docs/stages.md, fit-motion ([z_s, z_m^t, enc(x_0)] -> x_0 + offset)
// fitted to dnf.motion-samples files with frozen shape codes, or new motion codes against a
// frozen motion field. One optimiser step per batch covers all frames.
#include <map>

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
struct MotionSet {
  std::string name;
  torch::Tensor points;  // (F, N, 3): positions in frame t, frame 0 = rest
};

MotionSet read_motion_set(const std::string& path) {
  formats::MotionSamplesFile f = formats::read_motion_samples(path);
  MotionSet s;
  s.name = f.name;
  s.points = torch::from_blob(f.samples.points.data(), {f.samples.frames, f.samples.surface.size(), 3}, torch::kFloat32)
                 .clone();
  return s;
}
}  // namespace

FitReport fit_motion(const FitJob& job) {
  if (job.inputs.empty()) throw UsageError("no motion-samples inputs");
  if (job.shape_field.empty()) throw UsageError("fit-motion needs --shape-field SHAPE-FIELD.h5");
  io::check_output_path(job.output, job.force);
  configure_threads(job.threads);
  const torch::Device device = select_device(job.device);
  const FitSettings& s = job.settings;

  std::vector<MotionSet> sets;
  Field f;
  for (const auto& p : job.inputs) {
    sets.push_back(read_motion_set(p));
    f.names.push_back(sets.back().name);
    if (sets.back().points.size(0) != sets.front().points.size(0))
      throw InputError("has " + std::to_string(sets.back().points.size(0)) + " frames, " + job.inputs.front() +
                           " has " + std::to_string(sets.front().points.size(0)),
                       p, "sample every sequence with the same number of frames");
  }
  detail::check_unique_names(f.names, job.inputs);
  const int64_t I = static_cast<int64_t>(sets.size());
  const int64_t T = sets.front().points.size(0);

  // The frozen shape codes of these sequences, matched by name.
  const Field shape = read_field(job.shape_field, "shape");
  const int64_t Ls = shape.config.code_dims[0];
  {
    std::map<std::string, int64_t> row;
    for (size_t i = 0; i < shape.names.size(); ++i) row[shape.names[i]] = static_cast<int64_t>(i);
    std::vector<int64_t> rows;
    for (size_t i = 0; i < f.names.size(); ++i) {
      auto it = row.find(f.names[i]);
      if (it == row.end())
        throw InputError("sequence '" + f.names[i] + "' of " + job.inputs[i] + " has no shape code", job.shape_field,
                         "fit its shape first (fit-shape, or fit-shape --codes-only for new shapes)");
      rows.push_back(it->second);
    }
    f.shape_codes = shape.codes.index_select(0, torch::tensor(rows, torch::kInt64)).contiguous();
  }

  if (job.codes_only) {
    if (job.field.empty()) throw UsageError("--codes-only needs --field MOTION-FIELD.h5");
    Field base = read_field(job.field, "motion");
    if (base.config.code_dims[0] != Ls)
      throw InputError("motion field expects shape codes of size " + std::to_string(base.config.code_dims[0]) +
                           ", the shape field has " + std::to_string(Ls),
                       job.shape_field, "use the shape field the motion field was trained with");
    f.config = base.config;
    f.net = base.net;
  } else {
    f.config.kind = "motion";
    f.config.code_dims = {Ls, s.code_dim};
    f.config.frequencies = s.frequencies;
    f.config.width = s.width;
    f.config.depth = s.depth;
    f.config.skip_layer = s.skip_layer;
    f.config.output_dim = 3;
    f.config.output = "offset";
    f.config.weight_norm = true;
    f.config.validate("motion_field settings");
    torch::manual_seed(job.seed);
    f.net = FieldMLP(f.config);
  }
  const int64_t Lm = f.config.code_dims[1];
  f.net->to(device);
  f.net->set_compute_type(compute_type_for(s.precision, device));
  use_threads_for(f.net->compute_type(), device);
  if (f.net->compute_type() == torch::kBFloat16) cli::info("hidden layers compute in bfloat16 (precision " + s.precision + ")");
  f.codes = detail::random_normal({I, T, Lm}, 1.0 / Lm, job.seed, job.codes_only ? 4 : 3).to(device);
  const torch::Tensor zs_all = f.shape_codes.to(device);

  std::vector<torch::Tensor> points;
  for (auto& set : sets) points.push_back(set.points.to(device));
  const int64_t P = s.points_per_sequence;
  const int64_t Fq = f.config.frequencies;
  const bool mse = s.loss == "mse";

  detail::TrainSpec spec;
  spec.job = &job;
  spec.field = &f;
  spec.format = formats::field_format("motion");
  spec.instances = I;
  spec.frames = T;
  spec.draw = [&](const torch::Tensor& seqs, Rng& rng) {
    const torch::Tensor seqs_cpu = seqs.cpu();
    const int64_t* id = seqs_cpu.data_ptr<int64_t>();
    std::vector<torch::Tensor> tgt;
    for (int64_t i = 0; i < seqs_cpu.numel(); ++i) {
      // The same point indices in every frame.
      const torch::Tensor idx = detail::draw_indices(points[id[i]].size(1), P, rng).to(device);
      tgt.push_back(points[id[i]].index_select(1, idx));
    }
    const torch::Tensor y = torch::stack(tgt);     // (B, T, P, 3)
    return detail::FitBatch{seqs, y.select(1, 0), y};  // x: frame-0 points (B, P, 3)
  };
  spec.chunk_loss = [&](const detail::FitBatch& b, const Chunk& c, int64_t epoch) {
    const int64_t B = b.seqs.size(0);
    const torch::Tensor rows = b.seqs.narrow(0, c.item_lo, c.items());
    const torch::Tensor x0 = b.x.narrow(0, c.item_lo, c.items()).narrow(1, c.point_lo, c.points());  // (n, m, 3)
    const torch::Tensor y = b.y.narrow(0, c.item_lo, c.items()).narrow(1, c.frame_lo, c.frames()).narrow(2, c.point_lo, c.points());
    const torch::Tensor zm = f.codes.index_select(0, rows).narrow(1, c.frame_lo, c.frames());  // (n, g, Lm)
    const torch::Tensor zs = zs_all.index_select(0, rows).unsqueeze(1).expand({-1, c.frames(), -1});
    const torch::Tensor off = f.net->forward(torch::cat({zs, zm}, 2), positional_encoding(x0, Fq));  // (n, g, m, 3)
    const torch::Tensor diff = x0.unsqueeze(1) + off - y;
    // The mean over the batch's B x T x P x 3 coordinates, this chunk's share.
    torch::Tensor loss = (mse ? diff.pow(2) : diff.abs()).sum() / double(B * T * P * 3);
    // The code term once per (sequence, frame): mean over them of |z_m|^2 / Lm.
    if (c.first_of_item_frame())
      loss = loss + zm.pow(2).sum() * (s.reg_weight(epoch) / static_cast<double>(Lm) / double(B * T));
    return loss;
  };
  return detail::train(spec, device);
}

}  // namespace dnf::nn
