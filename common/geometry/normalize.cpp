// Normalisation and frame selection (see normalize.hpp).
#include "common/geometry/normalize.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/cli/program.hpp"
#include "common/io/error.hpp"
#include "common/io/mesh_io.hpp"

namespace dnf::geometry {

Normalization compute_normalization(const MeshSequence& seq, const std::string& where, double extent) {
  if (seq.num_frames <= 0 || seq.num_vertices <= 0) throw InputError("sequence has no vertices", where);
  const float* p = seq.frame(0);
  // Mean subtraction followed by bounding-box centring is a single translation; computing both in
  // double keeps the result independent of where the input sat.
  std::array<double, 3> mean{0, 0, 0};
  for (int64_t v = 0; v < seq.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) mean[k] += p[3 * v + k];
  for (auto& m : mean) m /= static_cast<double>(seq.num_vertices);
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (int64_t v = 0; v < seq.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) {
      const double c = p[3 * v + k] - mean[k];
      lo[k] = std::min(lo[k], c);
      hi[k] = std::max(hi[k], c);
    }
  double longest = 0;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, hi[k] - lo[k]);
  if (!(longest > 0) || !std::isfinite(longest))
    throw InputError("frame 0 is degenerate (all vertices at one point), cannot normalise", where);
  Normalization n;
  for (int k = 0; k < 3; ++k) n.translation[k] = mean[k] + 0.5 * (lo[k] + hi[k]);
  n.scale = extent / longest;
  return n;
}

void apply_normalization(MeshSequence& seq, const Normalization& n) {
  for (size_t i = 0; i < seq.positions.size(); ++i)
    seq.positions[i] = static_cast<float>((seq.positions[i] - n.translation[i % 3]) * n.scale);
}

std::vector<int64_t> select_frame_indices(int64_t available, const FrameSelection& sel, const std::string& where) {
  if (sel.stride < 1) throw UsageError("--frame-stride must be at least 1 (got " + std::to_string(sel.stride) + ")");
  if (sel.count < 0) throw UsageError("--frames must be 0 (all) or positive (got " + std::to_string(sel.count) + ")");
  const int64_t count = sel.count > 0 ? sel.count : (available - 1) / sel.stride + 1;
  const int64_t needed = (count - 1) * sel.stride + 1;
  if (needed > available && !sel.pad)
    throw InputError("sequence has " + std::to_string(available) + (available == 1 ? " frame" : " frames") + ", " +
                         std::to_string(count) + " frames at stride " + std::to_string(sel.stride) + " need " +
                         std::to_string(needed),
                     where,
                     "pass --frames " + std::to_string((available - 1) / sel.stride + 1) +
                         ", or --pad to repeat the last frame");
  std::vector<int64_t> idx(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) idx[i] = std::min(i * sel.stride, available - 1);
  return idx;
}

MeshSequence select_frames(const MeshSequence& seq, const std::vector<int64_t>& indices) {
  MeshSequence out;
  out.num_frames = static_cast<int64_t>(indices.size());
  out.num_vertices = seq.num_vertices;
  out.faces = seq.faces;
  out.attrs = seq.attrs;
  out.positions.resize(static_cast<size_t>(out.num_frames * out.num_vertices * 3));
  for (int64_t f = 0; f < out.num_frames; ++f)
    std::copy(seq.frame(indices[f]), seq.frame(indices[f]) + seq.num_vertices * 3, out.frame(f));
  return out;
}

PreparedSequence prepare_sequence(const std::string& path, const FrameSelection& sel) {
  return prepare_sequence(io::read_sequence(path), path, sel);
}

PreparedSequence prepare_sequence(MeshSequence seq, const std::string& path, const FrameSelection& sel) {
  const std::string where = path == "-" ? "<stdin>" : path;
  validate(seq, where);
  PreparedSequence p;
  p.input_frames = seq.num_frames;
  p.name = sequence_name(seq, path);
  p.source_frames = select_frame_indices(seq.num_frames, sel, where);
  const int64_t needed = (static_cast<int64_t>(p.source_frames.size()) - 1) * sel.stride + 1;
  if (needed > seq.num_frames)
    cli::warn(where + " has " + std::to_string(seq.num_frames) + " frames; padded to " +
              std::to_string(p.source_frames.size()) + " by repeating frame " + std::to_string(seq.num_frames - 1));
  p.sequence = select_frames(seq, p.source_frames);
  p.normalization = compute_normalization(p.sequence, where);
  apply_normalization(p.sequence, p.normalization);
  p.sequence.attrs["name"] = p.name;
  p.sequence.attrs["normalization_translation"] = p.normalization.translation;
  p.sequence.attrs["normalization_scale"] = p.normalization.scale;
  p.sequence.attrs["source_frames"] = p.source_frames;
  return p;
}

std::string sequence_name(const MeshSequence& seq, const std::string& path) {
  if (seq.attrs.contains("name") && seq.attrs["name"].is_string() && !seq.attrs["name"].get<std::string>().empty())
    return seq.attrs["name"].get<std::string>();
  if (path == "-" || path.empty()) return "stdin";
  std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const auto dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  return base;
}

}  // namespace dnf::geometry
