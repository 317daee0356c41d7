// sdf-bake's work (see sdf_bake.hpp).
#include "common/geometry/sdf_bake.hpp"

#include <mutex>

#include "common/cli/program.hpp"
#include "common/formats/samples.hpp"
#include "common/geometry/level_set.hpp"
#include "common/geometry/normalize.hpp"
#include "common/geometry/topology.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/error.hpp"
#include "common/io/vdb.hpp"

namespace dnf::geometry {


void apply_sdf_bake_settings(SdfBakeJob& job, const nlohmann::json& c) {
  job.sampling.uniform = c.at("uniform");
  job.sampling.near = c.at("near");
  job.sampling.near_dist = c.at("near_dist");
  job.resolution = c.at("resolution");
  job.band = c.at("band");
  if (job.sampling.uniform + job.sampling.near == 0) throw UsageError("--uniform and --near must not both be 0");
}

void sdf_bake(const SdfBakeJob& job) {
  if (job.grid_out == "-" && job.output == "-") throw UsageError("-o and --grid cannot both be stdout");
  io::check_output_path(job.output, job.force);
  if (!job.grid_out.empty()) io::check_output_path(job.grid_out, job.force);

  FrameSelection first_frame;
  first_frame.count = 1;
  const PreparedSequence prep = prepare_sequence(job.input, first_frame);
  const MeshSequence& seq = prep.sequence;
  const std::string where = job.input == "-" ? "<stdin>" : job.input;
  const Topology topo = analyze(seq.faces, seq.num_vertices);
  if (!topo.closed() || !topo.oriented())
    cli::info(where + ": frame 0 is not a closed, consistently oriented mesh (" + std::to_string(topo.boundary_edges) +
              " boundary, " + std::to_string(topo.nonmanifold_edges) + " non-manifold, " +
              std::to_string(topo.misoriented_edges) +
              " misoriented edges); signs come from winding numbers and hold away from the defects");
  const SignedDistance sd(seq.frame(0), seq.num_vertices, seq.faces);

  cli::Progress progress(prep.name, job.sampling.uniform + job.sampling.near);
  std::mutex progress_mutex;
  formats::SdfSamplesFile file;
  file.name = prep.name;
  file.normalization = prep.normalization;
  file.resolution = job.resolution;
  file.near_dist = job.sampling.near_dist;
  file.samples = sample_sdf(seq.frame(0), seq.num_vertices, seq.faces, sd, job.sampling, job.seed, where,
                            [&](int64_t done, int64_t) {
                              std::lock_guard<std::mutex> lock(progress_mutex);
                              progress.update(done);
                            });
  progress.finish();

  h5::Writer w(job.output, job.prov, job.force);
  formats::write_sdf_samples(w, file);
  openvdb::FloatGrid::Ptr grid;
  if (!job.grid_out.empty())
    grid = bake_level_set(seq.frame(0), seq.num_vertices, seq.faces, sd.distance(), sd.winding(), job.resolution, job.band);
  w.commit();
  if (grid) {
    io::RemoveUnlessKept samples_written(job.output);
    h5::Provenance vp = job.prov;
    vp.format = io::kLevelSetFormat;
    const nlohmann::json extra = {{"name", prep.name},
                                  {"normalization_translation", prep.normalization.translation},
                                  {"normalization_scale", prep.normalization.scale},
                                  {"resolution", job.resolution},
                                  {"band", job.band}};
    io::write_level_set(job.grid_out, grid, vp, job.force, extra);
    samples_written.keep();
  }
}

}  // namespace dnf::geometry
