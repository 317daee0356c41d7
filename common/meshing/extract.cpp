// Shape level set + mesh + per-frame motion (see extract.hpp).
#include "common/meshing/extract.hpp"

#include "common/geometry/level_set.hpp"

#include "common/meshing/components.hpp"

#include <cmath>

#include "common/cli/program.hpp"
#include "common/io/error.hpp"

namespace dnf::meshing {

Extracted extract_sequence(const SdfFunction& shape, const std::vector<PointMap>& frames, const GridOptions& opt) {
  Extracted out;
  out.level_set = evaluate_sdf(shape, opt);
  out.mesh = geometry::mesh_level_set(*out.level_set.grid, 0.0, opt.where);
  out.dropped_faces = drop_small_components(out.mesh, opt.min_component);
  const double t0 = cli::now_seconds();
  out.sequence = animate_mesh(out.mesh, frames, opt.where);
  out.motion_seconds = cli::now_seconds() - t0;
  return out;
}

MeshSequence animate_mesh(const Mesh& mesh, const std::vector<PointMap>& frames, const std::string& where) {
  MeshSequence s;
  s.num_vertices = mesh.num_vertices();
  s.faces = mesh.faces;
  std::vector<float> rest(3 * s.num_vertices);
  for (int64_t v = 0; v < s.num_vertices; ++v)
    for (int k = 0; k < 3; ++k) rest[3 * v + k] = mesh.vertices[v][k];
  if (frames.empty()) {
    s.num_frames = 1;
    s.positions = rest;
    return s;
  }
  s.num_frames = static_cast<int64_t>(frames.size());
  s.positions.resize(s.num_frames * 3 * s.num_vertices);
  for (int64_t f = 0; f < s.num_frames; ++f) {
    frames[f](rest.data(), s.num_vertices, s.frame(f));
    for (int64_t i = 0; i < 3 * s.num_vertices; ++i)
      if (!std::isfinite(s.frame(f)[i]))
        throw Failure("the motion field returned a non-finite position in frame " + std::to_string(f) +
                      (where.empty() ? "" : " (" + where + ")"));
  }
  return s;
}

void denormalize(MeshSequence& s, const std::array<double, 3>& t, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) throw InputError("normalisation scale must be positive", "--denormalize");
  for (size_t i = 0; i < s.positions.size(); ++i)
    s.positions[i] = static_cast<float>(s.positions[i] / scale + t[i % 3]);
}

}  // namespace dnf::meshing
