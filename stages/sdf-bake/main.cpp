// sdf-bake: signed-distance samples of a sequence's frame 0 for the shape field (the work is in
// common/geometry/sdf_bake.cpp).
#include "common/cli/preset.hpp"
#include "common/cli/program.hpp"
#include "common/geometry/sdf_bake.hpp"

int main(int argc, char** argv) {
  dnf::cli::Program prog(
      "sdf-bake",
      "Signed-distance samples of frame 0 (normalised): points uniform in [-1,1]^3 and near the surface, each "
      "with the exact signed distance at that point (CGAL distance, sign from fast winding numbers, so small "
      "holes and self-intersections keep right signs). Optionally the OpenVDB level set at --resolution.",
      "SEQ: .anime, dnf.mesh-sequence .h5, or one .obj/.ply/.off mesh ('-' = stdin); frame 0 is used",
      "dnf.sdf-samples HDF5 (-o, '-' = stdout); with --grid a dnf.level-set OpenVDB file (grid 'sdf')",
      "sdf-bake bear.anime -o bear.sdf.h5 --grid bear.vdb --preset demo");
  dnf::geometry::SdfBakeJob job;
  prog.app().add_option("input", job.input, "Mesh sequence or mesh ('-' reads stdin)")->required();
  prog.add_output("SDF samples to write (dnf.sdf-samples; '-' = stdout)");
  prog.app()
      .add_option("--grid", job.grid_out, "Also write the narrow-band level set of frame 0 here (.vdb)")
      ->type_name("PATH");
  prog.add_force();
  prog.add_seed();
  prog.add_threads();
  dnf::cli::PresetOptions opts(prog, "sdf_bake", dnf::geometry::sdf_bake_keys());
  return prog.run(argc, argv, [&] {
    const nlohmann::json config = opts.resolve();
    dnf::geometry::apply_sdf_bake_settings(job, config);
    job.output = prog.common().output;
    job.force = prog.common().force;
    job.seed = prog.common().seed;
    job.prov = prog.provenance("", config);
    dnf::geometry::sdf_bake(job);
  });
}
