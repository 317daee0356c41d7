// mesh-sample: correspondence samples of a mesh sequence for the motion field (docs/formats.md, training samples).
#include <string>

#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/formats/samples.hpp"
#include "common/geometry/motion_samples.hpp"
#include "common/geometry/normalize.hpp"
#include "common/io/atomic_file.hpp"
#include "common/io/mesh_io.hpp"

int main(int argc, char** argv) {
  using nlohmann::json;
  namespace geo = dnf::geometry;
  dnf::cli::Program prog(
      "mesh-sample",
      "Correspondence samples of a mesh sequence: area-weighted points on frame 0 stored as (triangle, "
      "barycentrics, normal offset), and their positions in every selected frame, all in the normalised space.",
      "SEQ: .anime, dnf.mesh-sequence .h5, or one .obj/.ply/.off mesh ('-' = stdin)",
      "dnf.motion-samples HDF5 (-o, '-' = stdout); with --mesh-out the normalised dnf.mesh-sequence",
      "mesh-sample bear.anime -o bear.motion.h5 --mesh-out bear.seq.h5 --preset demo");
  std::string input, mesh_out;
  int64_t stride = 1;
  bool pad = false;
  prog.app().add_option("input", input, "Mesh sequence to sample ('-' reads stdin)")->required();
  prog.add_output("Motion samples to write (dnf.motion-samples; '-' = stdout)");
  prog.app()
      .add_option("--mesh-out", mesh_out, "Also write the normalised, frame-selected sequence here (dnf.mesh-sequence)")
      ->type_name("PATH");
  prog.app()
      .add_option("--frame-stride", stride, "Keep every n-th input frame")
      ->check(CLI::Range(int64_t(1), int64_t(100000)))
      ->capture_default_str();
  prog.app().add_flag("--pad", pad, "Pad a sequence shorter than --frames by repeating its last frame");
  prog.add_force();
  prog.add_seed();
  prog.add_threads();
  dnf::cli::PresetOptions opts(prog, "mesh_sample", geo::mesh_sample_keys());
  return prog.run(argc, argv, [&] {
    const auto& common = prog.common();
    if (mesh_out == "-" && common.output == "-")
      throw dnf::UsageError("-o and --mesh-out cannot both be stdout");
    json config = opts.resolve();
    config["frame_stride"] = stride;
    config["pad"] = pad;
    geo::SurfaceSampling sampling;
    sampling.count = config["points"];
    sampling.distribution = geo::parse_offset_distribution(config["offset_dist"]);
    sampling.sigma = config["offset_sigma"];
    sampling.surface_fraction = config["surface_fraction"];
    geo::FrameSelection sel;
    sel.count = config["frames"];
    sel.stride = stride;
    sel.pad = pad;
    // Refuse existing outputs before any work.
    dnf::io::check_output_path(common.output, common.force);
    if (!mesh_out.empty()) dnf::io::check_output_path(mesh_out, common.force);

    const geo::PreparedSequence prep = geo::prepare_sequence(input, sel);
    const std::string where_in = input == "-" ? "<stdin>" : input;
    dnf::cli::info("sampling " + std::to_string(sampling.count) + " points of " + prep.name + " (" +
                   std::to_string(prep.sequence.num_frames) + " frames, " +
                   std::to_string(prep.sequence.num_faces()) + " triangles)");
    const geo::MotionSamples samples = geo::sample_motion(prep.sequence, sampling, common.seed, where_in);

    dnf::h5::Writer w(common.output, prog.provenance("", config), common.force);
    dnf::formats::write_motion_samples(w, {prep.name, prep.normalization, prep.source_frames, samples});
    w.commit();
    if (!mesh_out.empty()) {
      // Both outputs or neither.
      dnf::io::RemoveUnlessKept samples_written(common.output);
      dnf::io::write_sequence(mesh_out, prep.sequence, prog.provenance(dnf::io::kMeshSequenceFormat, config),
                              common.force);
      samples_written.keep();
    }
  });
}
