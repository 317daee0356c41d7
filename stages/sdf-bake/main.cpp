// sdf-bake: signed-distance samples of a sequence's frame 0 for the shape field (SPEC.md section 1).
#include <mutex>
#include <string>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/geometry/level_set.hpp"
#include "common/geometry/topology.hpp"
#include "common/geometry/normalize.hpp"
#include "common/geometry/sdf_samples.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/vdb.hpp"

int main(int argc, char** argv) {
  using nlohmann::json;
  namespace geo = dnf::geometry;
  dnf::cli::Program prog(
      "sdf-bake",
      "Signed-distance samples of frame 0 (normalised): points uniform in [-1,1]^3 and near the surface, each "
      "with the exact signed distance at that point (CGAL distance, sign from fast winding numbers, so small "
      "holes and self-intersections keep right signs). Optionally the OpenVDB level set at --resolution.",
      "SEQ: .anime, dnf.mesh-sequence .h5, or one .obj/.ply/.off mesh ('-' = stdin); frame 0 is used",
      "dnf.sdf-samples HDF5 (-o, '-' = stdout); with --grid a dnf.level-set OpenVDB file (grid 'sdf')",
      "sdf-bake bear.anime -o bear.sdf.h5 --grid bear.vdb --preset demo");
  std::string input, grid_out;
  prog.app().add_option("input", input, "Mesh sequence or mesh ('-' reads stdin)")->required();
  prog.add_output("SDF samples to write (dnf.sdf-samples; '-' = stdout)");
  prog.app()
      .add_option("--grid", grid_out, "Also write the narrow-band level set of frame 0 here (.vdb)")
      ->type_name("PATH");
  prog.add_force();
  prog.add_seed();
  prog.add_threads();
  dnf::cli::PresetOptions opts(prog.app(), "sdf_bake");
  opts.add("resolution", "Level-set resolution over [-1,1]^3 (voxel size 2/R)");
  opts.add("uniform", "Number of points uniform in [-1,1]^3");
  opts.add("near", "Number of points near the surface");
  opts.add("near_dist", "Near points lie within this distance of the surface");
  opts.add("band", "Half-width of the level set's narrow band (world units, at least the training clamp)");
  return prog.run(argc, argv, [&] {
    const auto& common = prog.common();
    if (grid_out == "-" && common.output == "-") throw dnf::UsageError("-o and --grid cannot both be stdout");
    const json config = opts.resolve();
    const std::string where = "preset " + opts.preset_name();
    geo::SdfSampling sampling;
    sampling.uniform = dnf::cli::require(config, "uniform", where).get<int64_t>();
    sampling.near = dnf::cli::require(config, "near", where).get<int64_t>();
    sampling.near_dist = dnf::cli::require(config, "near_dist", where).get<double>();
    const int resolution = dnf::cli::require(config, "resolution", where).get<int>();
    const double band = config.value("band", 0.1);
    if (resolution < 2) throw dnf::UsageError("--resolution must be at least 2");
    if (sampling.uniform < 0 || sampling.near < 0 || sampling.uniform + sampling.near == 0)
      throw dnf::UsageError("--uniform and --near must be >= 0 and not both 0");
    if (!(band > 0)) throw dnf::UsageError("--band must be positive");
    dnf::io::check_output_path(common.output, common.force);
    if (!grid_out.empty()) dnf::io::check_output_path(grid_out, common.force);

    geo::FrameSelection first_frame;
    first_frame.count = 1;
    const geo::PreparedSequence prep = geo::prepare_sequence(input, first_frame);
    const dnf::MeshSequence& seq = prep.sequence;
    const std::string where_in = input == "-" ? "<stdin>" : input;
    const geo::Topology topo = geo::analyze(seq.faces, seq.num_vertices);
    if (!topo.closed() || !topo.oriented())
      dnf::cli::info(where_in + ": frame 0 is not a closed, consistently oriented mesh (" +
                     std::to_string(topo.boundary_edges) + " boundary, " + std::to_string(topo.nonmanifold_edges) +
                     " non-manifold, " + std::to_string(topo.misoriented_edges) +
                     " misoriented edges); signs come from winding numbers and hold away from the defects");
    const geo::SignedDistance sd(seq.frame(0), seq.num_vertices, seq.faces);

    dnf::cli::Progress progress(prep.name, sampling.uniform + sampling.near);
    std::mutex progress_mutex;
    const geo::SdfSamples samples = geo::sample_sdf(
        seq.frame(0), seq.num_vertices, seq.faces, sd, sampling, common.seed, where_in, [&](int64_t done, int64_t) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress.update(done);
        });
    progress.finish();

    dnf::h5::Writer w(common.output, prog.provenance(geo::kSdfSamplesFormat, config), common.force);
    geo::write_sdf_samples(w, samples, prep.name, prep.normalization, resolution, sampling);
    if (!grid_out.empty()) {
      auto grid = geo::bake_level_set(seq.frame(0), seq.num_vertices, seq.faces, sd.distance(), sd.winding(),
                                        resolution, band);
      const json extra = {{"name", prep.name},
                          {"normalization_translation", prep.normalization.translation},
                          {"normalization_scale", prep.normalization.scale},
                          {"resolution", resolution},
                          {"band", band}};
      dnf::io::write_level_set(grid_out, grid, prog.provenance(dnf::io::kLevelSetFormat, config), common.force, extra);
    }
    w.commit();
  });
}
